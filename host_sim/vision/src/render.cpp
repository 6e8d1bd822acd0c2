#include "vfvision/render.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vfvision {

namespace {

// Distance from p to the segment a-b.
double segment_distance(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm();
}

// Per pixel, the squared distance from its centre to the nearest segment of
// the path, px^2, computed only in a band of `reach_px` around the path
// (pixels farther than that keep +inf). Long segments are cut into pieces so that
// each piece's bounding box stays small.
void distance_band(const std::vector<Vec2>& path_pixel, double reach_px, int width, int height, cv::Mat* out) {
  out->create(height, width, CV_32F);
  out->setTo(cv::Scalar(std::numeric_limits<float>::infinity()));
  cv::Mat& dist = *out;
  constexpr double kPiece_px = 16.0;
  for (std::size_t i = 0; i + 1 < path_pixel.size(); ++i) {
    const Vec2& a = path_pixel[i];
    const Vec2& b = path_pixel[i + 1];
    const double lo_c = std::min(a.x(), b.x()) - reach_px, hi_c = std::max(a.x(), b.x()) + reach_px;
    const double lo_r = std::min(a.y(), b.y()) - reach_px, hi_r = std::max(a.y(), b.y()) + reach_px;
    if (hi_c < 0 || hi_r < 0 || lo_c > width - 1 || lo_r > height - 1) continue;
    const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kPiece_px)));
    for (int k = 0; k < pieces; ++k) {
      const Vec2 pa = a + (b - a) * (static_cast<double>(k) / pieces);
      const Vec2 pb = a + (b - a) * (static_cast<double>(k + 1) / pieces);
      const int c0 = std::max(0, static_cast<int>(std::floor(std::min(pa.x(), pb.x()) - reach_px)));
      const int c1 = std::min(width - 1, static_cast<int>(std::ceil(std::max(pa.x(), pb.x()) + reach_px)));
      const int r0 = std::max(0, static_cast<int>(std::floor(std::min(pa.y(), pb.y()) - reach_px)));
      const int r1 = std::min(height - 1, static_cast<int>(std::ceil(std::max(pa.y(), pb.y()) + reach_px)));
      // Squared distances in float; the square root once per pixel, below.
      const auto ax = static_cast<float>(pa.x()), ay = static_cast<float>(pa.y());
      const auto abx = static_cast<float>(pb.x() - pa.x()), aby = static_cast<float>(pb.y() - pa.y());
      const float len2 = abx * abx + aby * aby;
      const float inv_len2 = len2 > 0 ? 1.0F / len2 : 0.0F;
      for (int r = r0; r <= r1; ++r) {
        auto* row = dist.ptr<float>(r);
        const float py = static_cast<float>(r) - ay;
        for (int c = c0; c <= c1; ++c) {
          const float px = static_cast<float>(c) - ax;
          const float u = std::clamp((px * abx + py * aby) * inv_len2, 0.0F, 1.0F);
          const float dx = px - u * abx, dy = py - u * aby;
          row[c] = std::min(row[c], dx * dx + dy * dy);
        }
      }
    }
  }
}

}  // namespace

double distance_to_polyline(const std::vector<Vec2>& polyline, const Vec2& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < polyline.size(); ++i)
    best = std::min(best, segment_distance(polyline[i], polyline[i + 1], p));
  if (polyline.size() == 1) best = (polyline[0] - p).norm();
  return best;
}

Renderer::Renderer(const RenderParams& look, const ImageGeometry& g) : look_(look), g_(g) {
  gain_.create(g.height_px, g.width_px, CV_32F);
  const double diag = std::hypot(g.width_px, g.height_px);
  const Vec2 shadow_pixel = g.to_pixel(look.shadow_offset_px);
  for (int r = 0; r < g.height_px; ++r) {
    auto* out = gain_.ptr<float>(r);
    for (int c = 0; c < g.width_px; ++c) {
      // Illumination falls off along the diagonal, from the top left.
      double gain = 1.0 - look.lighting_gradient * (static_cast<double>(c + r) / diag - 0.5);
      if (look.tool_shadow && look.shadow_radius_px > 0) {
        const double rho = (Vec2(c, r) - shadow_pixel).norm() / look.shadow_radius_px;
        // A soft disc: full depth inside 0.7 of the radius, smooth to none at 1.3.
        const double edge = std::clamp((rho - 0.7) / 0.6, 0.0, 1.0);
        gain *= 1.0 - look.shadow_depth * (1.0 - edge * edge * (3.0 - 2.0 * edge));
      }
      out[c] = static_cast<float>(gain);
    }
  }
}

void Renderer::render(const std::vector<Vec2>& path_plane_px, double half_width_px, std::uint64_t seed,
                      cv::Mat* frame) {
  const int w = g_.width_px, h = g_.height_px;
  std::vector<Vec2> path_pixel;
  path_pixel.reserve(path_plane_px.size());
  for (const Vec2& p : path_plane_px) path_pixel.push_back(g_.to_pixel(p));
  // Coverage of a pixel by the line: the linear ramp over one pixel at each
  // edge is the exact area of a square pixel cut by a straight edge along an
  // axis, and symmetric about the centre line for any direction.
  distance_band(path_pixel, half_width_px + 2.0, w, h, &cover_);
  cv::Mat& cover = cover_;
  const double outside2 = (half_width_px + 0.5) * (half_width_px + 0.5);
  for (int r = 0; r < h; ++r) {
    auto* d = cover.ptr<float>(r);
    for (int c = 0; c < w; ++c) {
      const auto d2 = static_cast<double>(d[c]);
      d[c] = d2 >= outside2 ? 0.0F : static_cast<float>(std::clamp(half_width_px + 0.5 - std::sqrt(d2), 0.0, 1.0));
    }
  }
  // The optics blur the printed pattern; the illumination is smooth already.
  if (look_.blur_sigma_px > 0) cv::GaussianBlur(cover, cover, cv::Size(0, 0), look_.blur_sigma_px);
  // Sensor noise: one draw per pixel, the same in each channel.
  cv::Mat& noise = noise_;
  noise.create(h, w, CV_32F);
  noise.setTo(cv::Scalar(0));
  if (look_.noise_sigma > 0) {
    cv::RNG rng(seed == 0 ? 0x9E3779B97F4A7C15ULL : seed);  // cv::RNG(0) would be its default seed
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar(0), cv::Scalar(look_.noise_sigma));
  }
  frame->create(h, w, CV_8UC3);
  std::array<float, 3> paper{}, ink_minus_paper{};
  for (std::size_t i = 0; i < 3; ++i) {
    paper[i] = static_cast<float>(look_.paper_bgr[i]);
    ink_minus_paper[i] = static_cast<float>(look_.ink_bgr[i] - look_.paper_bgr[i]);
  }
  for (int r = 0; r < h; ++r) {
    const auto* k = cover.ptr<float>(r);
    const auto* gain = gain_.ptr<float>(r);
    const auto* n = noise.ptr<float>(r);
    auto* out = frame->ptr<cv::Vec3b>(r);
    for (int c = 0; c < w; ++c)
      for (int ch = 0; ch < 3; ++ch) {
        const auto i = static_cast<std::size_t>(ch);
        out[c][ch] = cv::saturate_cast<std::uint8_t>(gain[c] * (paper[i] + ink_minus_paper[i] * k[c]) + n[c]);
      }
  }
}

void render_frame(const std::vector<Vec2>& path_plane_px, double half_width_px, const RenderParams& look,
                  const ImageGeometry& g, std::uint64_t seed, cv::Mat* frame) {
  Renderer(look, g).render(path_plane_px, half_width_px, seed, frame);
}

void draw_occluder(cv::Mat* frame, const ImageGeometry& g, const Vec2& centre_plane_px, double radius_px,
                   const std::array<double, 3>& bgr) {
  const Vec2 p = g.to_pixel(centre_plane_px);
  constexpr int kShift = 4;  // sub-pixel centre, 1/16 px
  cv::circle(*frame, cv::Point(static_cast<int>(std::lround(p.x() * 16)), static_cast<int>(std::lround(p.y() * 16))),
             static_cast<int>(std::lround(radius_px * 16)), cv::Scalar(bgr[0], bgr[1], bgr[2]), cv::FILLED,
             cv::LINE_AA, kShift);
}

}  // namespace vfvision
