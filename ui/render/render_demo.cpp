// derg_render_demo: flies N drones (default 4) for a few seconds with crossing targets and
// renders the final state headless (EGL) to a PNG; optionally times repeated frames.
//
//   derg_render_demo [--out frame.png] [--agents N] [--time s] [--size WxH] [--all-layers]
//                    [--repeat K] [--video out.mp4] [--samples S] [--hide LAYER]... [--dsm TYPE]
#include "core/scene/scene_builder.h"
#include "core/sim/simulation.h"
#include "ui/render/egl_context.h"
#include "ui/render/frame_output.h"
#include "ui/render/gl_renderer.h"

#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

using namespace derg;

namespace {

// N agents on a circle (or a grid for many), each targeting the opposite point.
sim::SimConfig demo_config(int n) {
  sim::SimConfig cfg;
  const world::Room& room = cfg.world.room;
  const Vec3 c = room.centre();
  if (n <= 12) {
    const double R = 1.3;
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * std::numbers::pi * i / n + 0.3;
      sim::AgentSetup s;
      s.p0 = Vec3(c.x() + R * std::cos(a), c.y() + R * std::sin(a), 1.0 + 0.1 * (i % 2));
      s.name = "cf" + std::to_string(i + 1);
      cfg.agents.push_back(s);
    }
  } else {
    const int side = int(std::ceil(std::sqrt(double(n))));
    const double step = std::min(0.34, (room.size().x() - 0.5) / side);
    for (int i = 0; i < n; ++i) {
      sim::AgentSetup s;
      s.p0 = Vec3(c.x() + (i % side - 0.5 * (side - 1)) * step, c.y() + (i / side - 0.5 * (side - 1)) * step,
                  0.8 + 0.3 * (i % 3));
      s.name = "cf" + std::to_string(i + 1);
      cfg.agents.push_back(s);
    }
    cfg.agent_radius = 0.05;
    cfg.governor.sphere_radius = std::min(cfg.governor.sphere_radius, 0.08);
    cfg.governor.tube_radius_max = std::min(cfg.governor.tube_radius_max, 0.08);
  }
  if (n <= 12) cfg.world.cylinders.push_back({0.9, -0.6, 0.15});
  return cfg;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "derg_frame.png", video;
  int n = 4, width = 1280, height = 720, repeat = 1, samples = 4;
  double t_end = 2.0;
  bool all_layers = false;
  std::vector<std::string> hide;  // layers to switch off
  std::string dsm;                // governor DSM type name (governor::kDsmTypeNames); empty: default
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "derg_render_demo: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") out = next();
    else if (a == "--agents") n = std::atoi(next());
    else if (a == "--time") t_end = std::atof(next());
    else if (a == "--size") { if (std::sscanf(next(), "%dx%d", &width, &height) != 2) { std::fprintf(stderr, "--size wants WxH\n"); return 2; } }
    else if (a == "--all-layers") all_layers = true;
    else if (a == "--repeat") repeat = std::atoi(next());
    else if (a == "--video") video = next();
    else if (a == "--samples") samples = std::atoi(next());
    else if (a == "--hide") hide.push_back(next());
    else if (a == "--dsm") dsm = next();
    else {
      std::fprintf(stderr, "usage: derg_render_demo [--out PNG] [--agents N] [--time s] [--size WxH] "
                           "[--all-layers] [--repeat K] [--video MP4] [--samples S] [--hide LAYER]... [--dsm TYPE]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  if (n < 1 || repeat < 1) {
    std::fprintf(stderr, "derg_render_demo: --agents and --repeat must be >= 1\n");
    return 2;
  }

  sim::SimConfig cfg = demo_config(n);
  if (!dsm.empty()) {
    bool found = false;
    for (std::size_t k = 0; k < governor::kDsmTypeNames.size(); ++k)
      if (dsm == governor::kDsmTypeNames[k]) {
        cfg.governor.dsm = static_cast<governor::DsmType>(k);
        found = true;
      }
    if (!found) {
      std::fprintf(stderr, "derg_render_demo: unknown --dsm %s (lyapunov, optimal_lyapunov, trajectory)\n", dsm.c_str());
      return 2;
    }
  }
  std::unique_ptr<sim::Simulation> sim;
  try {
    sim = std::make_unique<sim::Simulation>(cfg);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "derg_render_demo: %s\n", e.what());
    return 1;
  }
  // Targets: the point opposite each start through the room centre's vertical axis.
  const Vec3 c = cfg.world.room.centre();
  for (int i = 0; i < n; ++i) {
    const Vec3 p = cfg.agents[i].p0;
    sim->set_target(i, Vec3(2 * c.x() - p.x(), 2 * c.y() - p.y(), p.z() + 0.3));
  }

  ui::FrameOptions fo;
  const std::filesystem::path op(out);
  fo.frames_dir = video.empty() ? (op.parent_path().empty() ? std::string(".") : op.parent_path().string()) : "";
  fo.video_path = video;
  fo.width = width;
  fo.height = height;
  fo.samples = samples;
  fo.scene.title = "derg demo";
  if (all_layers) {
    fo.scene.layers.nav_field = true;
    fo.scene.layers.labels = true;
  }
  for (const std::string& h : hide) {
    scene::Layers& L = fo.scene.layers;
    bool* f = h == "room" ? &L.room : h == "floor_grid" ? &L.floor_grid : h == "obstacles" ? &L.obstacles
            : h == "drones" ? &L.drones : h == "targets" ? &L.targets : h == "references" ? &L.references
            : h == "trails" ? &L.trails : h == "safety" ? &L.safety : h == "prediction" ? &L.prediction
            : h == "nav_field" ? &L.nav_field : h == "comm_graph" ? &L.comm_graph : h == "labels" ? &L.labels
            : h == "hud" ? &L.hud : nullptr;
    if (!f) {
      std::fprintf(stderr, "derg_render_demo: unknown layer %s\n", h.c_str());
      return 2;
    }
    *f = false;
  }
  std::string err;
  auto fout = ui::FrameOutput::open(fo, cfg, err);
  if (!fout) {
    std::fprintf(stderr, "derg_render_demo: %s\n", err.c_str());
    return 1;
  }
  // Fly, feeding the trails at 30 Hz and writing video frames if asked.
  const double dt_frame = 1.0 / 30.0;
  double next_frame = 0.0;
  while (sim->time() < t_end) {
    sim->step();
    if (sim->time() >= next_frame) {
      fout->builder().observe(sim->record());
      if (!video.empty() && !fout->write(*sim, err)) {
        std::fprintf(stderr, "derg_render_demo: %s\n", err.c_str());
        return 1;
      }
      next_frame += dt_frame;
    }
  }
  if (video.empty()) {
    if (!fout->write(*sim, err)) {
      std::fprintf(stderr, "derg_render_demo: %s\n", err.c_str());
      return 1;
    }
    // FrameOutput names frames frame_NNNNNN.png; rename it to the requested name.
    const std::filesystem::path written = std::filesystem::path(fo.frames_dir) / "frame_000000.png";
    std::error_code ec;
    std::filesystem::rename(written, op, ec);
    if (ec) {
      std::fprintf(stderr, "derg_render_demo: cannot rename %s to %s: %s\n", written.c_str(), out.c_str(), ec.message().c_str());
      return 1;
    }
    std::printf("%s: %d agents, t = %.2f s, %dx%d, %d MSAA, %s; png %.1f ms\n", out.c_str(), n, sim->time(), width,
                height, samples, fout->gl_renderer().c_str(), fout->last_output_ms());
    if (repeat > 1) {
      // Timing with the same pieces FrameOutput uses (no PNG): wall and process CPU time.
      auto cpu_ms = [] {
        timespec ts{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
        return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
      };
      auto wall_ms = [] {
        timespec ts{};
        clock_gettime(CLOCK_MONOTONIC, &ts);
        return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
      };
      auto ctx = ui::EglContext::create(err);
      ui::OffscreenTarget target;
      ui::GlRenderer renderer;
      if (!ctx || !target.create(width, height, samples, err) || !renderer.init(err)) {
        std::fprintf(stderr, "derg_render_demo: %s\n", err.c_str());
        return 1;
      }
      const scene::Camera cam = scene::SceneBuilder::default_camera(cfg, double(width) / height);
      scene::DrawList list;
      std::vector<unsigned char> rgb(size_t(width) * height * 3);
      double w_build = 0, w_draw = 0, w_read = 0, c_total = 0, w_best = 1e9;
      for (int k = 0; k <= repeat; ++k) {  // frame 0 warms up (shader JIT)
        const double c0 = cpu_ms(), t0 = wall_ms();
        fout->builder().build(*sim, width, height, list);
        const double t1 = wall_ms();
        target.bind();
        renderer.render(list, cam, width, height);
        ui::gl_finish();
        const double t2 = wall_ms();
        target.read_rgb(rgb.data());
        const double t3 = wall_ms(), c1 = cpu_ms();
        if (k == 0) continue;
        w_build += t1 - t0;
        w_draw += t2 - t1;
        w_read += t3 - t2;
        c_total += c1 - c0;
        w_best = std::min(w_best, t3 - t0);
      }
      const auto& st = renderer.stats();
      std::printf("per frame, mean of %d: build %.1f ms, draw %.1f ms, readback %.1f ms, total %.1f ms wall "
                  "(best %.1f ms), %.1f ms CPU (all threads); %d draw calls, %d instances, %d line segments, "
                  "%d overlay triangles\n",
                  repeat, w_build / repeat, w_draw / repeat, w_read / repeat, (w_build + w_draw + w_read) / repeat,
                  w_best, c_total / repeat, st.draw_calls, st.instances, st.line_segments, st.overlay_triangles);
    }
  }
  if (!fout->close(err)) {
    std::fprintf(stderr, "derg_render_demo: %s\n", err.c_str());
    return 1;
  }
  if (!video.empty()) std::printf("%s: %d frames (%s)\n", video.c_str(), fout->frames_written(), fout->codec().c_str());
  return 0;
}
