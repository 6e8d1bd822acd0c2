#include "vf/board/sim/board.hpp"

#include <new>

namespace vf::board::sim {
namespace {
Board g_board;
}  // namespace

Board& initialize() {
  g_board.~Board();
  return *new (&g_board) Board();
}

}  // namespace vf::board::sim
