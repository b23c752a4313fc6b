#include "wetgrain/io/svg_force_chains.hpp"
#include "wetgrain/io/xml_escape.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "wetgrain/io/atomic_file.hpp"

namespace wetgrain::io {

namespace {

constexpr double caption_band_px = 24.0;
constexpr double degrees_per_radian = 57.295779513082320876798;

// Pixel coordinates to a thousandth of a pixel: plenty for any renderer, and short.
std::string pixels(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.3f", value);
  // "-0.000" and "0.000" are the same point; print one of them so the output is canonical.
  if (std::string(text) == "-0.000") return "0.000";
  return text;
}

// Rectangle widths carry the force ratio, so they keep six significant digits even when tiny.
std::string width(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}


double force_magnitude(const SnapshotContact& c) {
  return std::hypot(c.total_normal, c.tangential);
}

void check_options(const ForceChainOptions& options) {
  if (!(options.threshold_fraction >= 0.0 && options.threshold_fraction < 1.0)) {
    throw std::invalid_argument("force chains SVG: threshold_fraction must lie in [0, 1)");
  }
  if (!(options.max_force_width_px > 0.0)) {
    throw std::invalid_argument("force chains SVG: max_force_width_px must be positive");
  }
  if (options.image_width_px <= 0 || options.image_height_px <= 0) {
    throw std::invalid_argument("force chains SVG: image size must be positive");
  }
  if (!(options.margin_px >= 0.0)) {
    throw std::invalid_argument("force chains SVG: margin_px must not be negative");
  }
}

void check_grain_index(int index, const Snapshot& snapshot, const char* where) {
  if (index < 0 || static_cast<std::size_t>(index) >= snapshot.grains.size()) {
    throw std::invalid_argument(std::string("force chains SVG: ") + where + " names grain " +
                                std::to_string(index) + " of " +
                                std::to_string(snapshot.grains.size()));
  }
}

// Model coordinates [m] to pixels: uniform scale, drawing centred in the free area, y flipped.
class ScreenMap {
 public:
  ScreenMap(const Snapshot& snapshot, const ForceChainOptions& options) {
    double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
    double y_min = x_min, y_max = -x_min;
    for (const SnapshotGrain& g : snapshot.grains) {
      x_min = std::min(x_min, g.position.x - g.radius);
      x_max = std::max(x_max, g.position.x + g.radius);
      y_min = std::min(y_min, g.position.y - g.radius);
      y_max = std::max(y_max, g.position.y + g.radius);
    }
    if (snapshot.grains.empty()) x_min = x_max = y_min = y_max = 0.0;
    const double free_width = std::max(options.image_width_px - 2.0 * options.margin_px, 1.0);
    const double free_height =
        std::max(options.image_height_px - 2.0 * options.margin_px -
                     (options.draw_caption ? caption_band_px : 0.0),
                 1.0);
    const double extent_x = x_max - x_min, extent_y = y_max - y_min;
    scale_ = std::min(extent_x > 0.0 ? free_width / extent_x : 1.0,
                      extent_y > 0.0 ? free_height / extent_y : 1.0);
    x_min_ = x_min;
    y_max_ = y_max;
    left_ = options.margin_px + 0.5 * (free_width - extent_x * scale_);
    top_ = options.margin_px + 0.5 * (free_height - extent_y * scale_);
  }

  Vec2 operator()(const Vec2& p) const {
    return {left_ + (p.x - x_min_) * scale_, top_ + (y_max_ - p.y) * scale_};
  }
  double length(double metres) const { return metres * scale_; }

 private:
  double scale_ = 1.0, x_min_ = 0.0, y_max_ = 0.0, left_ = 0.0, top_ = 0.0;
};

std::string caption(const Snapshot& snapshot, const ForceChainOptions& options, double max_force) {
  std::string text = options.title.empty() ? snapshot.label : options.title;
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "t = %.6g s", snapshot.time);
  if (!text.empty()) text += "  |  ";
  text += buffer;
  std::snprintf(buffer, sizeof buffer, "  |  Maximum force: %.3g N", max_force);
  text += buffer;
  if (options.threshold_fraction > 0.0) {
    std::snprintf(buffer, sizeof buffer, "  |  forces above %.3g%% of the maximum",
                  100.0 * options.threshold_fraction);
    text += buffer;
  }
  if (options.negative_only) text += "  |  negative total normal forces only";
  return text;
}

}  // namespace

std::string force_chains_svg(const Snapshot& snapshot, const ForceChainOptions& options) {
  check_options(options);
  for (const SnapshotContact& c : snapshot.contacts) {
    check_grain_index(c.i, snapshot, "a contact");
    check_grain_index(c.j, snapshot, "a contact");
  }
  for (int index : snapshot.boundary) check_grain_index(index, snapshot, "the boundary");

  double max_force = 0.0;
  for (const SnapshotContact& c : snapshot.contacts) {
    max_force = std::max(max_force, force_magnitude(c));
  }
  const ScreenMap to_screen(snapshot, options);
  const std::string image_width = std::to_string(options.image_width_px);
  const std::string image_height = std::to_string(options.image_height_px);

  std::string out;
  out.reserve(1024 + 110 * snapshot.grains.size() + 170 * snapshot.contacts.size());
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + image_width + "\" height=\"" +
         image_height + "\" viewBox=\"0 0 " + image_width + " " + image_height + "\">\n";
  // An opaque background: black strokes on a transparent image vanish in dark-themed viewers.
  out += "<rect class=\"background\" x=\"0\" y=\"0\" width=\"" + image_width + "\" height=\"" +
         image_height + "\" fill=\"white\"/>\n";

  if (options.draw_grains) {
    out += "<g class=\"grains\" fill=\"none\" stroke=\"#a0a0a0\" stroke-width=\"0.5\">\n";
    for (const SnapshotGrain& g : snapshot.grains) {
      const Vec2 centre = to_screen(g.position);
      out += "<circle cx=\"" + pixels(centre.x) + "\" cy=\"" + pixels(centre.y) + "\" r=\"" +
             pixels(to_screen.length(g.radius)) + "\"/>\n";
    }
    out += "</g>\n";
  }

  if (options.draw_boundary && snapshot.boundary.size() >= 2) {
    out += "<polygon class=\"boundary\" fill=\"none\" stroke=\"#2f5fb0\" stroke-width=\"1\" "
           "points=\"";
    for (std::size_t k = 0; k < snapshot.boundary.size(); ++k) {
      const Vec2 p = to_screen(snapshot.grains[snapshot.boundary[k]].position);
      if (k > 0) out += ' ';
      out += pixels(p.x) + "," + pixels(p.y);
    }
    out += "\"/>\n";
  }

  // Figure 10: a filled rectangle for a positive total normal force, a dotted one for negative.
  out += "<g class=\"forces\">\n";
  const double threshold = options.threshold_fraction * max_force;
  for (const SnapshotContact& c : snapshot.contacts) {
    const double force = force_magnitude(c);
    if (options.threshold_fraction > 0.0 && !(force > threshold)) continue;
    if (options.negative_only && !(c.total_normal < 0.0)) continue;
    const Vec2 a = to_screen(snapshot.grains[c.i].position);
    const Vec2 b = to_screen(snapshot.grains[c.j].position);
    const Vec2 middle = 0.5 * (a + b);
    const double length = norm(b - a);
    const double thickness = max_force > 0.0 ? options.max_force_width_px * force / max_force : 0.0;
    const double angle = std::atan2(b.y - a.y, b.x - a.x) * degrees_per_radian;
    const bool negative = c.total_normal < 0.0;
    out += negative ? "<rect class=\"force-negative\" fill=\"none\" stroke=\"black\" "
                      "stroke-width=\"0.75\" stroke-dasharray=\"1.5,1.5\""
                    : "<rect class=\"force-positive\" fill=\"black\"";
    out += " x=\"" + pixels(middle.x - 0.5 * length) + "\" y=\"" +
           pixels(middle.y - 0.5 * thickness) + "\" width=\"" + pixels(length) + "\" height=\"" +
           width(thickness) + "\" transform=\"rotate(" + pixels(angle) + " " + pixels(middle.x) +
           " " + pixels(middle.y) + ")\"/>\n";
  }
  out += "</g>\n";

  if (options.draw_caption) {
    out += "<text class=\"caption\" x=\"" + pixels(options.margin_px) + "\" y=\"" +
           pixels(options.image_height_px - options.margin_px) +
           "\" font-family=\"sans-serif\" font-size=\"13\" fill=\"black\">" +
           xml_escape(caption(snapshot, options, max_force)) + "</text>\n";
  }
  out += "</svg>\n";
  return out;
}

void write_force_chains_svg(const std::string& path, const Snapshot& snapshot,
                            const ForceChainOptions& options) {
  write_file_atomically(path, force_chains_svg(snapshot, options));
}

}  // namespace wetgrain::io
