// Pendulum and CartPole drawn as Gymnasium's classic-control tasks draw them (pendulum.py and
// cartpole.py, render_mode="rgb_array"): the same shapes, sizes and colours on Gymnasium's canvas
// (500 × 500 and 600 × 400 pixels, y up), scaled to the frame and centred.

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "envs/cartpole_continuous.h"
#include "experiments/video/cairo_frame.h"
#include "experiments/video/scene.h"

namespace cdm::experiments::video {
namespace {

void set_rgb(cairo_t* cr, int r, int g, int b) { cairo_set_source_rgb(cr, r / 255.0, g / 255.0, b / 255.0); }

// A polygon of canvas points, filled.
void fill_polygon(cairo_t* cr, const std::vector<std::pair<double, double>>& points) {
  cairo_move_to(cr, points[0].first, points[0].second);
  for (size_t i = 1; i < points.size(); ++i) cairo_line_to(cr, points[i].first, points[i].second);
  cairo_close_path(cr);
  cairo_fill(cr);
}

void fill_circle(cairo_t* cr, double x, double y, double r) {
  cairo_new_sub_path(cr);
  cairo_arc(cr, x, y, r, 0, 2 * M_PI);
  cairo_fill(cr);
}

std::pair<double, double> rotated(double x, double y, double angle) {
  return {x * std::cos(angle) - y * std::sin(angle), x * std::sin(angle) + y * std::cos(angle)};
}

class ClassicScene : public Scene {
 public:
  ClassicScene(int width, int height, double canvas_w, double canvas_h)
      : Scene(width, height), canvas_w_(canvas_w), canvas_h_(canvas_h), surface_(width, height) {}

  void draw(const envs::Env& env, Frame& frame) override {
    cairo_t* cr = surface_.cr();
    cairo_identity_matrix(cr);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    // Gymnasium's canvas, y up, scaled to fit and centred.
    const double s = std::min(width() / canvas_w_, height() / canvas_h_);
    cairo_translate(cr, (width() - s * canvas_w_) / 2, (height() + s * canvas_h_) / 2);
    cairo_scale(cr, s, -s);
    draw_canvas(cr, env.state());
    surface_.store(frame);
  }

 protected:
  virtual void draw_canvas(cairo_t* cr, const std::vector<double>& state) = 0;

 private:
  double canvas_w_, canvas_h_;
  CairoFrame surface_;
};

// pendulum.py: a rod of length 1 (bound 2.2 on each side), θ = 0 upright, counter-clockwise.
class PendulumScene : public ClassicScene {
 public:
  PendulumScene(int w, int h) : ClassicScene(w, h, 500, 500) {}

 protected:
  void draw_canvas(cairo_t* cr, const std::vector<double>& state) override {
    const double scale = 500 / (2.2 * 2), offset = 250;
    const double rod_length = 1 * scale, rod_width = 0.2 * scale;
    const double angle = state.at(0) + M_PI / 2;
    std::vector<std::pair<double, double>> rod;
    for (const auto& [x, y] : {std::pair{0.0, -rod_width / 2}, std::pair{0.0, rod_width / 2},
                               std::pair{rod_length, rod_width / 2}, std::pair{rod_length, -rod_width / 2}}) {
      const auto [rx, ry] = rotated(x, y, angle);
      rod.emplace_back(rx + offset, ry + offset);
    }
    set_rgb(cr, 204, 77, 77);
    fill_polygon(cr, rod);
    fill_circle(cr, offset, offset, rod_width / 2);
    const auto [ex, ey] = rotated(rod_length, 0, angle);
    fill_circle(cr, ex + offset, ey + offset, rod_width / 2);
    set_rgb(cr, 0, 0, 0);
    fill_circle(cr, offset, offset, 0.05 * scale);
  }
};

// cartpole.py: the track 2 × 2.4 wide, a 50 × 30 cart whose top is 100 px up, a pole of twice the
// half length tilted clockwise by θ.
class CartPoleScene : public ClassicScene {
 public:
  CartPoleScene(int w, int h) : ClassicScene(w, h, 600, 400) {}

 protected:
  void draw_canvas(cairo_t* cr, const std::vector<double>& x) override {
    using envs::CartPoleContinuous;
    const double scale = 600 / (CartPoleContinuous::kXThreshold * 2);
    const double polewidth = 10, polelen = scale * (2 * CartPoleContinuous::kHalfLength);
    const double cartwidth = 50, cartheight = 30, axleoffset = cartheight / 4;
    const double cartx = x.at(0) * scale + 600 / 2.0, carty = 100;
    set_rgb(cr, 0, 0, 0);
    fill_polygon(cr, {{cartx - cartwidth / 2, carty - cartheight / 2},
                      {cartx - cartwidth / 2, carty + cartheight / 2},
                      {cartx + cartwidth / 2, carty + cartheight / 2},
                      {cartx + cartwidth / 2, carty - cartheight / 2}});
    std::vector<std::pair<double, double>> pole;
    for (const auto& [px, py] :
         {std::pair{-polewidth / 2, -polewidth / 2}, std::pair{-polewidth / 2, polelen - polewidth / 2},
          std::pair{polewidth / 2, polelen - polewidth / 2}, std::pair{polewidth / 2, -polewidth / 2}}) {
      const auto [rx, ry] = rotated(px, py, -x.at(2));
      pole.emplace_back(rx + cartx, ry + carty + axleoffset);
    }
    set_rgb(cr, 202, 152, 101);
    fill_polygon(cr, pole);
    set_rgb(cr, 129, 132, 203);
    fill_circle(cr, cartx, carty + axleoffset, polewidth / 2);
    set_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_move_to(cr, 0, carty);
    cairo_line_to(cr, 600, carty);
    cairo_stroke(cr);
  }
};

}  // namespace

std::unique_ptr<Scene> make_classic_scene(const envs::Env& env, int width, int height) {
  const auto& name = env.spec().name;
  if (name == "pendulum") return std::make_unique<PendulumScene>(width, height);
  if (name == "cartpole_continuous") return std::make_unique<CartPoleScene>(width, height);
  throw RenderError(fmt::format("environment '{}' has no picture: videos are drawn for pendulum, "
                                "cartpole_continuous and the MuJoCo tasks",
                                name));
}

}  // namespace cdm::experiments::video
