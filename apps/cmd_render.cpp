// `laserbt render --out DIR --frames N --seed S [--set easy|hard|no_spot_mix] [--flicker F]
//  [--light-changes F] [--json]`: writes a labelled image folder (DESIGN.md format) from the
// simulated camera (drivers/sim/dataset.h; lights.csv for the hard sets).
// `laserbt render --out DIR --set dwell_clips --clips N [--clip-frames F] [--tremor RAD]
//  [--changing-leds F] [--moving-objects N] [--flicker F] [--light-changes F] --seed S`:
// clips of a user resting the spot on a target in the hard conditions
// (drivers/sim/world/dwell_clips.h). Both take --resolution WxH (a D435 colour mode; 640x480
// by default).

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "apps/commands.h"
#include "core/clock.h"
#include "drivers/sim/dataset.h"
#include "drivers/sim/reference_scene.h"
#include "drivers/sim/world/dwell_clips.h"

namespace laserbt::apps {

namespace {

struct RenderArgs {
  std::string out;
  int frames = 100;
  std::uint64_t seed = 1;
  std::string set = "easy";
  bool no_depth = false;
  double no_spot_fraction = 0.2;
  bool json = false;
  bool bench = false;
  int clips = -1;  // dwell_clips: number of clips (required there, refused elsewhere)
  int clip_frames = drivers::sim::world::ClipSetOptions{}.frames_per_clip;
  double tremor = drivers::sim::world::ClipSetOptions{}.tremor_amplitude;
  double changing_leds = drivers::sim::world::ClipSetOptions{}.changing_leds;
  int moving_objects = drivers::sim::world::ClipSetOptions{}.moving_objects;
  bool moving_objects_given = false;
  double flicker = drivers::sim::world::ClipSetOptions{}.flicker;
  double light_changes = drivers::sim::world::ClipSetOptions{}.light_changes;
  bool light_given = false;  // --flicker or --light-changes
  bool frames_given = false;
  bool tremor_given = false;
  bool changing_leds_given = false;
  std::string resolution;  // WxH; empty: 640x480
  double exposure_target = 1.0;
};

// The colour intrinsics of a D435 mode of `width` x `height`: its colour camera's focal length
// scales with the image height from the default 640x480 mode's (615 px at 480 rows, about 922
// at 720), the principal point at the centre.
drivers::CameraIntrinsics d435Mode(int width, int height) {
  const drivers::CameraIntrinsics vga;
  drivers::CameraIntrinsics K;
  K.width = width;
  K.height = height;
  K.fx = K.fy = vga.fy * height / vga.height;
  K.cx = 0.5 * width;
  K.cy = 0.5 * height;
  return K;
}

// --resolution WxH -> the intrinsics, or nothing after a message naming the problem.
std::optional<drivers::CameraIntrinsics> parseResolution(const std::string& text) {
  if (text.empty()) return drivers::CameraIntrinsics{};
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < 64 ||
      h < 48 || w > 4096 || h > 4096 || w % 2 != 0 || h % 2 != 0) {
    std::cerr << "laserbt render: --resolution must be WIDTHxHEIGHT, even, from 64x48 to "
                 "4096x4096 (e.g. 1280x720), got '"
              << text << "'\n";
    return std::nullopt;
  }
  return d435Mode(w, h);
}

int runRenderClips(const RenderArgs& args) {
  if (args.clips < 0 || args.frames_given) {
    std::cerr << "laserbt render: --set dwell_clips takes --clips N (>= 0) and --clip-frames F "
                 "instead of --frames\n";
    return 2;
  }
  drivers::sim::world::ClipSetOptions options;
  options.clips = args.clips;
  options.frames_per_clip = args.clip_frames;
  options.seed = args.seed;
  options.no_spot_fraction = args.no_spot_fraction;
  options.tremor_amplitude = args.tremor;
  options.changing_leds = args.changing_leds;
  options.moving_objects = args.moving_objects;
  options.flicker = args.flicker;
  options.light_changes = args.light_changes;
  options.exposure_target = args.exposure_target;
  const std::optional<drivers::CameraIntrinsics> K = parseResolution(args.resolution);
  if (!K) return 2;
  options.intrinsics = *K;
  if (args.no_depth) {
    std::cerr << "laserbt render: dwell clips always carry depth (the spot pipeline needs it)\n";
    return 2;
  }
  const SteadyClock clock;
  const Timestamp start = clock.now();
  drivers::sim::world::ClipSetResult result;
  try {
    result = drivers::sim::world::writeClipSet(options, args.out);
  } catch (const std::invalid_argument& e) {
    std::cerr << "laserbt render: " << e.what() << "\n";
    return 2;
  }
  const double seconds = toSeconds(clock.now() - start);
  if (!result.frames.ok) {
    std::cerr << "laserbt render: " << result.frames.error << "\n";
    return 1;
  }
  std::cout << "wrote " << result.clips << " clips (" << result.spot_clips
            << " with the user pointing, " << (result.clips - result.spot_clips)
            << " with the laser off) of " << options.frames_per_clip << " frames at " << options.fps
            << " Hz, seed " << args.seed << ", to " << args.out << " in " << seconds << " s; "
            << result.frames.with_spot << " of " << result.frames.frames
            << " frames show the spot\n";
  if (args.json) {
    const nlohmann::json j = {{"out", args.out},
                              {"set", args.set},
                              {"seed", args.seed},
                              {"clips", result.clips},
                              {"spot_clips", result.spot_clips},
                              {"frames", result.frames.frames},
                              {"with_spot", result.frames.with_spot}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

// Render-only timing (no PNG writing): the reference table with 20 primitives and a spot,
// then hard-set frames (scene building included).
int runRenderBench(const RenderArgs& args) {
  using namespace drivers::sim;
  const int frames = args.frames > 0 ? args.frames : 100;
  ReferenceSceneOptions options;
  Scene scene = makeReferenceScene(options);
  std::mt19937_64 rng(args.seed);
  std::uniform_real_distribution<double> ux(0.2, 0.7), uy(-0.3, 0.3), us(0.03, 0.08);
  while (scene.primitives.size() < 16) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    const double s = us(rng);
    X.translation() = Eigen::Vector3d(ux(rng), uy(rng), 0.5 * s);
    scene.add(Primitive::box(X, Eigen::Vector3d(s, s, s), Material::plain({0.6, 0.3, 0.2})));
  }
  for (int i = 0; i < 4; ++i) {
    scene.add(Primitive::sphere({ux(rng), uy(rng), 0.004}, 0.004, Material::led({3.0, 0.2, 0.1})));
  }
  CameraRenderer renderer(CameraParams{});
  LaserSpot spot;
  const auto hit = castRay(scene, spot.emitter, Eigen::Vector3d(0.45, 0.05, 0.0) - spot.emitter);
  if (hit) {
    spot.point = hit->point;
    spot.normal = hit->normal;
  }
  RenderedFrame frame;
  renderer.render(scene, spot, rng, frame);  // warm-up: buffers and tables
  const SteadyClock clock;
  const std::clock_t cpu0 = std::clock();
  const Timestamp t0 = clock.now();
  for (int i = 0; i < frames; ++i) renderer.render(scene, spot, rng, frame);
  const double wall_ms = 1000.0 * toSeconds(clock.now() - t0) / frames;
  const double cpu_ms = 1000.0 * static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC / frames;

  const Timestamp t1 = clock.now();
  const std::clock_t cpu1 = std::clock();
  for (int i = 0; i < frames; ++i) {
    const SceneConditions c = sampleConditions(DatasetKind::kHard, 0.2, rng);
    renderConditions(c, renderer, rng);
  }
  const double hard_wall_ms = 1000.0 * toSeconds(clock.now() - t1) / frames;
  const double hard_cpu_ms =
      1000.0 * static_cast<double>(std::clock() - cpu1) / CLOCKS_PER_SEC / frames;
  std::cout << "render 640x480, " << scene.primitives.size() << " primitives + spot: " << wall_ms
            << " ms/frame wall, " << cpu_ms << " ms/frame CPU (" << frames << " frames)\n"
            << "hard-set frame (scene build + render): " << hard_wall_ms << " ms wall, "
            << hard_cpu_ms << " ms CPU\n";
  if (args.json) {
    const nlohmann::json j = {
        {"primitives", scene.primitives.size()}, {"frames", frames},
        {"render_ms_per_frame", wall_ms},        {"render_cpu_ms_per_frame", cpu_ms},
        {"hard_frame_ms", hard_wall_ms},         {"hard_frame_cpu_ms", hard_cpu_ms}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

int runRender(const RenderArgs& args) {
  if (args.bench) return runRenderBench(args);
  if (args.out.empty()) {
    std::cerr << "laserbt render: --out DIR is required\n";
    return 2;
  }
  if (args.set == "dwell_clips") return runRenderClips(args);
  if (args.clips >= 0 || args.tremor_given || args.changing_leds_given ||
      args.moving_objects_given) {
    std::cerr << "laserbt render: --clips, --tremor, --changing-leds and --moving-objects are for "
                 "--set dwell_clips\n";
    return 2;
  }
  if (args.light_given && args.set == "easy") {
    std::cerr << "laserbt render: --flicker and --light-changes are for the hard, no_spot_mix and "
                 "dwell_clips sets\n";
    return 2;
  }
  drivers::sim::DatasetOptions options;
  try {
    options.kind = drivers::sim::parseDatasetKind(args.set);
  } catch (const std::invalid_argument& e) {
    std::cerr << "laserbt render: " << e.what() << " or dwell_clips\n";
    return 2;
  }
  options.frames = args.frames;
  options.seed = args.seed;
  options.write_depth = !args.no_depth;
  options.hard_no_spot_fraction = args.no_spot_fraction;
  options.flicker = args.flicker;
  options.light_changes = args.light_changes;
  options.exposure_target = args.exposure_target;
  const std::optional<drivers::CameraIntrinsics> K = parseResolution(args.resolution);
  if (!K) return 2;
  options.intrinsics = *K;
  if (args.frames < 0 || args.no_spot_fraction < 0.0 || args.no_spot_fraction > 1.0) {
    std::cerr << "laserbt render: --frames must be >= 0 (got " << args.frames
              << ") and --no-spot-fraction in [0, 1] (got " << args.no_spot_fraction << ")\n";
    return 2;
  }
  // Wall time of the whole run, for the operator (apps may read the steady clock).
  const SteadyClock clock;
  const Timestamp start = clock.now();
  const drivers::sim::DatasetResult result = drivers::sim::writeDataset(options, args.out);
  const double seconds = toSeconds(clock.now() - start);
  if (!result.ok) {
    std::cerr << "laserbt render: " << result.error << "\n";
    return 1;
  }
  const double ms_per_frame = result.frames > 0 ? 1000.0 * seconds / result.frames : 0.0;
  std::cout << "wrote " << result.frames << " frames (" << result.with_spot << " with a spot, "
            << (result.frames - result.with_spot) << " without, of which " << result.unrecorded
            << " have a spot in view that changes the image by less than "
            << options.min_spot_contrast << " levels) of set '" << args.set << "' seed "
            << args.seed << " to " << args.out << " in " << seconds << " s (" << ms_per_frame
            << " ms/frame including PNG writing)\n";
  if (args.json) {
    const nlohmann::json j = {{"out", args.out},
                              {"set", args.set},
                              {"seed", args.seed},
                              {"frames", result.frames},
                              {"with_spot", result.with_spot},
                              {"without_spot", result.frames - result.with_spot},
                              {"unrecorded_spot", result.unrecorded},
                              {"ms_per_frame", ms_per_frame}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

}  // namespace

void addRenderCommand(CLI::App& app, CommandResult& result) {
  auto* cmd = app.add_subcommand(
      "render",
      "Write a labelled image folder (PNG + depth/ + labels.csv) from the simulated camera");
  auto args = std::make_shared<RenderArgs>();
  cmd->add_option("--out", args->out,
                  "Output folder (created if missing); required unless --bench");
  cmd->add_option("--frames", args->frames, "Number of images")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Seed: each frame is a function of (seed, index)")
      ->capture_default_str();
  cmd->add_option("--set", args->set,
                  "Conditions: easy, hard, no_spot_mix, or dwell_clips (clips of a user resting "
                  "the spot on a target, hard conditions)")
      ->capture_default_str();
  cmd->add_option("--no-spot-fraction", args->no_spot_fraction,
                  "hard set: share of frames without a spot")
      ->capture_default_str();
  cmd->add_option("--clips", args->clips, "dwell_clips: number of clips");
  cmd->add_option("--clip-frames", args->clip_frames, "dwell_clips: frames per clip (30 Hz)")
      ->capture_default_str();
  cmd->add_option("--tremor", args->tremor,
                  "dwell_clips: the simulated user's head tremor, bound per axis [rad]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--changing-leds", args->changing_leds,
                  "dwell_clips: share of the LEDs that blink or pulse (0..1; leds.csv says which)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--moving-objects", args->moving_objects,
                  "dwell_clips: objects that move across the table in every clip (moving.csv)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--flicker", args->flicker,
                  "dwell_clips: share of the clips lit by lamps that flicker (rolling-shutter "
                  "bands; lights.csv); hard, no_spot_mix: share of the frames")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--light-changes", args->light_changes,
                  "dwell_clips: share of the clips whose room light changes once, auto exposure "
                  "following (lights.csv); hard, no_spot_mix: share of the frames taken before "
                  "auto exposure caught up (gain off by 1/2.5..2.5)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--resolution", args->resolution,
                  "Image size WIDTHxHEIGHT as a D435 colour mode (focal length 615 px per 480 "
                  "rows, principal point centred); default 640x480");
  cmd->add_option("--exposure-target", args->exposure_target,
                  "Where the camera's exposure puts white paper, as a share of the white level "
                  "(1: just below clipping)")
      ->check(CLI::Range(0.2, 1.0))
      ->capture_default_str();
  cmd->add_flag("--no-depth", args->no_depth, "Do not write the depth/ folder");
  cmd->add_flag("--json", args->json, "End with one JSON object on the last line");
  cmd->add_flag("--bench", args->bench,
                "Write nothing: time rendering (--frames frames, default 100) and print it");
  cmd->callback([cmd, args, &result] {
    args->frames_given = cmd->count("--frames") > 0;
    args->tremor_given = cmd->count("--tremor") > 0;
    args->changing_leds_given = cmd->count("--changing-leds") > 0;
    args->moving_objects_given = cmd->count("--moving-objects") > 0;
    args->light_given = cmd->count("--flicker") + cmd->count("--light-changes") > 0;
    result.exit_code = runRender(*args);
  });
}

}  // namespace laserbt::apps
