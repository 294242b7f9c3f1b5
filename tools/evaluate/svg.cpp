#include "tools/evaluate/svg.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace rassl::tools {
namespace {

std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string TickLabel(double value, double step) {
  if (std::abs(value) < 1e-12 * std::max(1.0, step)) return "0";
  if (step >= 1.0) return fmt::format("{:.0f}", value);
  const int decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return fmt::format("{:.{}f}", value, decimals);
}

}  // namespace

Svg::Svg(double width, double height) : width_(width), height_(height) {
  Rect(0, 0, width, height, "white");
}

void Svg::Rect(double x, double y, double w, double h, const std::string& fill, double opacity,
               const std::string& stroke) {
  body_ += fmt::format(
      "<rect x=\"{:g}\" y=\"{:g}\" width=\"{:g}\" height=\"{:g}\" fill=\"{}\" "
      "fill-opacity=\"{:g}\" stroke=\"{}\"/>\n",
      x, y, w, h, fill, opacity, stroke);
}

void Svg::Line(double x0, double y0, double x1, double y1, const std::string& stroke, double width,
               const std::string& dash) {
  body_ += fmt::format(
      "<line x1=\"{:g}\" y1=\"{:g}\" x2=\"{:g}\" y2=\"{:g}\" stroke=\"{}\" "
      "stroke-width=\"{:g}\"{}/>\n",
      x0, y0, x1, y1, stroke, width,
      dash.empty() ? "" : fmt::format(" stroke-dasharray=\"{}\"", dash));
}

void Svg::Polyline(const std::vector<std::pair<double, double>>& points, const std::string& stroke,
                   double width, double opacity) {
  if (points.empty()) return;
  std::string list;
  for (const auto& [x, y] : points) list += fmt::format("{:.2f},{:.2f} ", x, y);
  body_ += fmt::format(
      "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{:g}\" "
      "stroke-opacity=\"{:g}\" stroke-linejoin=\"round\"/>\n",
      list, stroke, width, opacity);
}

void Svg::Circle(double cx, double cy, double r, const std::string& fill, double opacity) {
  body_ += fmt::format(
      "<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:g}\" fill=\"{}\" fill-opacity=\"{:g}\"/>\n", cx,
      cy, r, fill, opacity);
}

void Svg::Ellipse(double cx, double cy, double rx, double ry, double angle_deg,
                  const std::string& stroke, double opacity) {
  body_ += fmt::format(
      "<ellipse cx=\"{:.2f}\" cy=\"{:.2f}\" rx=\"{:.2f}\" ry=\"{:.2f}\" "
      "transform=\"rotate({:.2f} {:.2f} {:.2f})\" fill=\"none\" stroke=\"{}\" "
      "stroke-opacity=\"{:g}\"/>\n",
      cx, cy, rx, ry, angle_deg, cx, cy, stroke, opacity);
}

void Svg::Text(double x, double y, const std::string& text, double size, const std::string& anchor,
               double rotate_deg) {
  const std::string rotate =
      rotate_deg == 0.0 ? ""
                        : fmt::format(" transform=\"rotate({:g} {:g} {:g})\"", rotate_deg, x, y);
  body_ += fmt::format(
      "<text x=\"{:g}\" y=\"{:g}\" font-family=\"sans-serif\" font-size=\"{:g}\" "
      "text-anchor=\"{}\"{}>{}</text>\n",
      x, y, size, anchor, rotate, Escape(text));
}

std::string Svg::str() const {
  return fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:g}\" height=\"{:g}\" "
      "viewBox=\"0 0 {:g} {:g}\">\n{}</svg>\n",
      width_, height_, width_, height_, body_);
}

double NiceStep(double range, int count) {
  if (!(range > 0.0) || count < 1) return 1.0;
  const double raw = range / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * power >= raw) return m * power;
  }
  return 10.0 * power;
}

Chart::Chart(Svg& svg, double left, double top, double width, double height, double x_min,
             double x_max, double y_min, double y_max, bool log_y)
    : svg_(svg),
      left_(left),
      top_(top),
      width_(width),
      height_(height),
      x_min_(x_min),
      x_max_(x_max > x_min ? x_max : x_min + 1.0),
      y_min_(y_min),
      y_max_(y_max > y_min ? y_max : y_min + 1.0),
      log_y_(log_y) {
  if (log_y_) {
    y_min_ = std::log10(std::max(y_min, 1e-300));
    y_max_ = std::log10(std::max(y_max, 1e-300));
    if (!(y_max_ > y_min_)) y_max_ = y_min_ + 1.0;
  }
}

double Chart::X(double x) const { return left_ + (x - x_min_) / (x_max_ - x_min_) * width_; }

double Chart::Y(double y) const {
  const double value = log_y_ ? std::log10(std::max(y, 1e-300)) : y;
  const double clamped = std::clamp(value, y_min_, y_max_);
  return top_ + height_ - (clamped - y_min_) / (y_max_ - y_min_) * height_;
}

void Chart::DrawAxes(const std::string& x_title, const std::string& y_title, int x_ticks,
                     int y_ticks) {
  svg_.Rect(left_, top_, width_, height_, "none", 0.0, "#444");

  // x ticks.
  const double x_step = NiceStep(x_max_ - x_min_, x_ticks);
  for (double x = std::ceil(x_min_ / x_step) * x_step; x <= x_max_ + 1e-9 * x_step; x += x_step) {
    svg_.Line(X(x), top_ + height_, X(x), top_ + height_ + 4, "#444");
    svg_.Line(X(x), top_, X(x), top_ + height_, "#ddd", 0.5);
    svg_.Text(X(x), top_ + height_ + 16, TickLabel(x, x_step), 11, "middle");
  }

  // y ticks: decades on a log axis, nice steps otherwise.
  const double y_step = log_y_ ? 1.0 : NiceStep(y_max_ - y_min_, y_ticks);
  for (double v = std::ceil(y_min_ / y_step) * y_step; v <= y_max_ + 1e-9 * y_step; v += y_step) {
    const double pixel = top_ + height_ - (v - y_min_) / (y_max_ - y_min_) * height_;
    svg_.Line(left_ - 4, pixel, left_, pixel, "#444");
    svg_.Line(left_, pixel, left_ + width_, pixel, "#ddd", 0.5);
    const std::string label = log_y_ ? fmt::format("1e{:.0f}", v) : TickLabel(v, y_step);
    svg_.Text(left_ - 7, pixel + 4, label, 11, "end");
  }

  svg_.Text(left_ + width_ / 2, top_ + height_ + 34, x_title, 12, "middle");
  svg_.Text(left_ - 48, top_ + height_ / 2, y_title, 12, "middle", -90);
}

}  // namespace rassl::tools
