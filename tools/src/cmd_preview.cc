// `shapetrack preview SCENARIO [--at T] --out FILE.png`: one still frame of the scenario at time
// T (simulated up to T), every object labelled with its id, to check a scenario by eye while it
// is written.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "command.h"
#include "render_args.h"
#include "scenario_args.h"
#include "shapetrack/render/scene.h"
#include "shapetrack/render/video.h"
#include "shapetrack/sim/recorder.h"

namespace shapetrack::tools {
namespace {

struct PreviewArgs {
  std::string scenario;
  std::string out;
  double at = 0.0;
  ViewArgs view;
};

void AddPreview(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<PreviewArgs>();
  CLI::App* cmd = app.add_subcommand("preview", "Render one still frame of a scenario at time T (PNG)");
  cmd->add_option("scenario", args->scenario, "scenario YAML file")->required();
  cmd->add_option("--out", args->out, "output PNG file")->required();
  cmd->add_option("--at", args->at, "time in s")->capture_default_str();
  AddViewArgs(*cmd, args->view, "fixed", "simulation seed", "draw the laser beams of the last sweep");
  cmd->callback([args, &exit_code]() {
    render::CanvasOptions canvas_options;
    try {
      render::ParseSize(args->view.size, canvas_options.width, canvas_options.height);
    } catch (const std::invalid_argument& e) {
      throw BadInput(std::string("preview: --size: ") + e.what());
    }
    RequireValid("preview: --size", canvas_options.Validate());
    const sim::ScenarioSpec spec = LoadScenarioArg(args->scenario);
    if (!(args->at >= 0.0) || args->at > spec.duration + 1e-9)
      throw BadInput("preview: --at " + std::to_string(args->at) + " is outside the scenario [0, " +
                     std::to_string(spec.duration) + "] s");
    sim::Simulation sim(spec, args->view.seed);
    sim::SimulationRecorder recorder(sim, spec);
    // Simulate up to T (the sweep that contains T, so its points are shown).
    while (!sim.Done()) {
      const sim::SimFrame frame = sim.Step();
      recorder.Add(frame);
      if (frame.end_time >= args->at - 1e-9) break;
    }
    TempDir tmp("shapetrack-preview");
    recorder.Write(tmp.path());
    render::LoadedRun record = render::LoadRun(tmp.path());
    AddScenarioLayout(spec, sim, record);
    render::FrameOptions fo;
    fo.label_objects = true;
    fo.draw_beams = args->view.beams;
    fo.camera = render::CameraFromString(args->view.follow);
    RequireValid("preview", fo.Validate());
    if (fo.camera.mode == render::CameraMode::kFollowObject && !record.truth.count(fo.camera.object))
      throw BadInput("preview: --follow: no object '" + fo.camera.object + "' in " + args->scenario);
    const render::FrameRenderer renderer(record, fo);
    render::Canvas canvas(canvas_options);
    const double t = std::min(args->at, record.EndTime());
    render::WritePng(renderer.Render(canvas, t), args->out);
    std::fprintf(stderr, "preview: %s at t = %.2f s -> %s\n", args->scenario.c_str(), t, args->out.c_str());
    exit_code = 0;
  });
}

}  // namespace
}  // namespace shapetrack::tools

SHAPETRACK_COMMAND("preview", &shapetrack::tools::AddPreview);
