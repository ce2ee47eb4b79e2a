// The table of groundwork's subcommands. Each entry's run() gets argv starting at the command name
// and returns the process exit code (0 ok, 1 failed on bad input, 2 bad usage). The commands that
// need QtWidgets and VTK (gui, screenshot) have no run() in the groundwork executable: it hands
// them to groundwork-gui (`helper`, app/gui_main.cpp), so that the headless commands load none of
// those libraries (docs/install.md).
#pragma once

namespace gw::app {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);
  const char* helper = nullptr;  // the executable that runs it when run is null
};

int runPerceive(int argc, char** argv);
int runRegister(int argc, char** argv);
int runBench(int argc, char** argv);
int runAsk(int argc, char** argv);
int runVerify(int argc, char** argv);
int runGui(int argc, char** argv);
int runScreenshot(int argc, char** argv);
int runPlan(int argc, char** argv);
int runReplan(int argc, char** argv);
int runExportSlmDataset(int argc, char** argv);
int runApprove(int argc, char** argv);
int runExecute(int argc, char** argv);
int runWorldgen(int argc, char** argv);
int runEval(int argc, char** argv);
int runOperator(int argc, char** argv);
int runCalibrate(int argc, char** argv);


inline const auto& commandTable() {
  static const Command table[] = {
      {"perceive", "sensor data -> annotated image, confidence map and scene.json", runPerceive},
      {"register", "project a LiDAR scan into a camera image (KITTI calibration)", runRegister},
      {"bench", "benchmarks that print JSON figures (bench perceive --pcd FILE)", runBench},
      {"ask", "one planning request to a model backend -> request, raw and parsed answer", runAsk},
      {"verify", "check a plan against a scene -> findings, executability, task success", runVerify},
      {"gui", "the operator workbench (gui [FILE] [--task TEXT --backend offline --run])", nullptr, "groundwork-gui"},
      {"screenshot", "render the workbench window to a PNG (screenshot --scene FILE --out FILE.png)", nullptr, "groundwork-gui"},
      {"plan", "the supervised planning loop, headless -> DIR/session.json and the archive", runPlan},
      {"replan", "re-plan what remains after K steps on a newer view -> DIR2/plan.json, DIR2/diff.json", runReplan},
      {"export-slm-dataset", "supervisor training pairs (JSON lines) from the archive", runExportSlmDataset},
      {"approve", "record an operator's approval of a verified plan (content hash, scene, operator)", runApprove},
      {"execute", "run an approved plan: execute --plan F --approval A --robot sim|rosbridge", runExecute},
      {"worldgen", "a synthetic work cell with exact ground truth (worldgen --task 1..4 --seed S --out DIR)", runWorldgen},
      {"eval", "the paper's four tasks x systems x trials -> results.json, table.md (eval merge joins shards)", runEval},
      {"calibrate", "camera to robot base: a ChArUco board at a known pose, hand-eye pairs, or a table-frame guess", runCalibrate},
      {"operator", "operator signing keys: operator init --name NAME (Ed25519)", runOperator},
  };
  return table;
}

}  // namespace gw::app
