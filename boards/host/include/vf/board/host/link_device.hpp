#pragma once
// Opening the byte links a host process talks over. Every descriptor comes
// back non-blocking.
//   /dev/...            a tty (or pty slave) in raw mode, 8N1, at `baud`
//   unix:PATH           connect to a UNIX stream socket
//   unix-listen:PATH    listen on PATH, accept one connection
//   tcp:HOST:PORT       connect over TCP (TCP_NODELAY)
//   tcp-listen:PORT     listen on PORT, accept one connection
//   pty                 a new pseudo-terminal; its slave's path is returned in
//                       `peer`, for the other side to open
#include <string>

namespace vf::board::host {

struct OpenedLink {
  int fd = -1;
  std::string peer;   // pty: the slave path
  std::string error;  // what went wrong, naming the device; empty when fd >= 0
  int keep_open = -1;  // pty: the slave, held open (raw) so the master never sees a hang-up
};

OpenedLink open_link(const std::string& spec, int baud);
void close_link(OpenedLink& link);

// Puts a tty into raw 8N1 at `baud`. Returns an error text, empty on success.
std::string make_raw_tty(int fd, int baud);

}  // namespace vf::board::host
