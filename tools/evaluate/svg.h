// A small SVG writer for `rassl evaluate`'s pictures: shapes in pixel
// coordinates, and a Chart that maps data coordinates into a plot area with
// labelled axes. Text is escaped; numbers are written with %g.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace rassl::tools {

class Svg {
 public:
  Svg(double width, double height);

  void Rect(double x, double y, double w, double h, const std::string& fill, double opacity = 1.0,
            const std::string& stroke = "none");
  void Line(double x0, double y0, double x1, double y1, const std::string& stroke,
            double width = 1.0, const std::string& dash = "");
  void Polyline(const std::vector<std::pair<double, double>>& points, const std::string& stroke,
                double width = 1.5, double opacity = 1.0);
  void Circle(double cx, double cy, double r, const std::string& fill, double opacity = 1.0);
  // An ellipse with radii rx, ry rotated by angle_deg (counter-clockwise on
  // screen is negative y, so callers pass the screen angle).
  void Ellipse(double cx, double cy, double rx, double ry, double angle_deg,
               const std::string& stroke, double opacity = 1.0);
  // anchor: "start", "middle" or "end".
  void Text(double x, double y, const std::string& text, double size = 12.0,
            const std::string& anchor = "start", double rotate_deg = 0.0);

  std::string str() const;

 private:
  double width_;
  double height_;
  std::string body_;
};

// A plot area inside an Svg: data (x, y) -> pixels, with axes and ticks.
class Chart {
 public:
  // The area's top-left corner and size in pixels, and the data ranges.
  Chart(Svg& svg, double left, double top, double width, double height, double x_min, double x_max,
        double y_min, double y_max, bool log_y = false);

  double X(double x) const;
  double Y(double y) const;
  std::pair<double, double> operator()(double x, double y) const { return {X(x), Y(y)}; }
  double left() const { return left_; }
  double top() const { return top_; }
  double width() const { return width_; }
  double height() const { return height_; }

  // Frame, ticks at "nice" steps, and the axis titles.
  void DrawAxes(const std::string& x_title, const std::string& y_title, int x_ticks = 8,
                int y_ticks = 5);

 private:
  Svg& svg_;
  double left_, top_, width_, height_;
  double x_min_, x_max_, y_min_, y_max_;
  bool log_y_;
};

// A tick step of 1, 2 or 5 times a power of ten giving about `count` ticks.
double NiceStep(double range, int count);

}  // namespace rassl::tools
