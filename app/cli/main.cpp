// pamc-cli: the headless face of the PAMC Studio core, for scripts and tests.
#include "CliArgs.h"
#include "Commands.h"

#include "pamc/core/Calibration.h"
#include "pamc/core/Errors.h"

#include <array>
#include <exception>
#include <iostream>

namespace {

using pamc::cli::Command;

constexpr std::array kCommands{
    Command{"calibrate", "calibrate --input SAMPLES.json [--method M] [--output RESULT.json]",
            "Locate the robot base in the tracker reference; the pamc-result/1 JSON goes to stdout.",
            &pamc::cli::runCalibrate},
    Command{"compare", "compare A.json B.json",
            "Print dp (mm) and dtheta (deg) between two results' base poses, eq. (6) and (7).",
            &pamc::cli::runCompare},
    Command{"track", "track --source URI [--count N] [--timeout S] [--record SESSION.jsonl]",
            "Print tracker frames as JSON lines: {\"t\": s, \"bodies\": {\"name\": 4x4 or null}}.",
            &pamc::cli::runTrack},
    Command{"robot", "robot --source URI state | movej J1 ... Jn [--speed PCT] [--timeout S] [--config STUDIO.json] [--calibration RESULT.json]",
            "Print the robot state (joints in degrees, flange in base) or move to joint angles in degrees, the path checked for collisions first.",
            &pamc::cli::runRobot},
    Command{"simulate", "simulate --scenario pamc|multi-pose|single-axis|small-rotation --out SAMPLES.json [--truth T.json] [--seed N] [--count N]",
            "Capture pamc-samples/1 data in the simulated studio (--truth writes the hidden answer).",
            &pamc::cli::runSimulate},
    Command{"fake-tracker",
            "fake-tracker [--port P] [--source URI|simple] [--rate HZ] [--host H] [--duration S] [--follow-robot URI] "
            "[--separate-bodies] [--truth T.json]",
            "Serve a tracker (default sim://) over OpenIGTLink: TRANSFORM, or TDATA after STT_TDATA; --follow-robot puts "
            "the simulated arm where that robot reports, --separate-bodies sends each body in its own message.",
            &pamc::cli::runFakeTracker},
    Command{"fake-robot",
            "fake-robot [--port P] [--model rm65b|rm75b] [--joints J1,...] [--tool X,Y,Z,RX,RY,RZ] [--pretty] [--duration S] "
            "[--log FILE]",
            "Run a simulated Realman controller speaking its JSON/TCP protocol; --tool reports a tool frame's pose (mm, deg) "
            "instead of the flange's; --log writes the commands it received.",
            &pamc::cli::runFakeRobot},
    Command{"teleop",
            "teleop --tracker URI --robot URI --calibration RESULT.json [--config STUDIO.json] [--duration S] "
            "[--mode aligned|relative] [--scale X] [--events FILE] [--record-take TAKE.json]",
            "Run safety-governed teleoperation headless, engaged from the start; JSON lines of state, halts and why "
            "engagement is blocked; --events writes the event log; --record-take keeps the streamed targets as a "
            "take; SIGINT/SIGTERM slow-stops the robot (exit 130).",
            &pamc::cli::runTeleop},
    Command{"capture",
            "capture --tracker URI --robot URI --config STUDIO.json --out SAMPLES.json [--frames N] [--body NAME] "
            "[--poses N] [--yes] [--timeout S]",
            "Capture pamc-samples/1 from the devices: N frames in place, or with --poses N (and --yes) at planned, "
            "collision-checked postures; each flange pose checked against the model; SIGINT stops the robot (exit 130).",
            &pamc::cli::runCapture},
    Command{"track-camera",
            "track-camera --robot URI --calibration RESULT.json [--config STUDIO.json] --freed HOST:PORT "
            "[--camera-id N] [--rate HZ] [--duration S]",
            "Send the camera pose (from the joints the robot reports) as FreeD D1 over UDP at a steady rate, "
            "default 50 Hz; JSON lines each second; SIGINT/SIGTERM stops (exit 130).",
            &pamc::cli::runTrackCamera},
    Command{"take",
            "take play --robot URI --take TAKE.json [--config STUDIO.json] [--calibration RESULT.json] [--speed X] "
            "[--loop N] [--yes] [--events FILE] | info TAKE.json [--config STUDIO.json] | make --keyframes KEYS.json "
            "--path joint|camera [--config STUDIO.json] --out TAKE.json",
            "Play a pamc-take/1 through the safety governor (to the start at reduced speed with --yes; exit 4 "
            "halted, 2 refused before motion, 130 on SIGINT), or print its duration, peak joint speeds and fastest "
            "speed factor, or make a keyframed take through KEYS.json's postures (a C2 path in joint or camera space, "
            "timed within the caps; never overwrites).",
            &pamc::cli::runTake},
    Command{"experiment", "experiment --scenario paper|default --repeat N --out DIR [--seed S] [--crbm-error-mm X] [--crbm-error-deg X]",
            "Rerun the paper's comparison on the simulated studio: N PAMC, multi-pose (2, 3, 6, 12 postures) and "
            "manual calibrations; every result and the report go to DIR.",
            &pamc::cli::runExperiment},
    Command{"report", "report RESULTS.json... [--reference RESULT.json] --out DIR [--figure-methods M,...]",
            "Per method mean, std and CV of dp, dtheta (against the reference, default the mean PAMC result) and "
            "time: report.csv, report.html, fig8.png, fig9.png.",
            &pamc::cli::runReport},
};

void printHelp(std::ostream& out) {
  out << "pamc-cli: PAMC Studio's calibration core on the command line\n\n"
         "Usage:\n";
  for (const Command& c : kCommands) out << "  pamc-cli " << c.synopsis << "\n      " << c.summary << "\n";
  out << "  pamc-cli --help\n\nMethods:";
  for (const pamc::core::Method m : pamc::core::allMethods()) out << ' ' << pamc::core::methodName(m);
  out << "\n\n"
         "Exit codes: 0 success; 2 unusable input or usage (one line on stderr names the file,\n"
         "sample and key); 3 the data cannot determine the answer (the line says which poses to\n"
         "add); 1 any other failure.\n";
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> words(argv + 1, argv + argc);
  if (words.empty()) {
    printHelp(std::cerr);
    return 2;
  }
  if (words.front() == "--help" || words.front() == "-h" || words.front() == "help") {
    printHelp(std::cout);
    return 0;
  }
  for (const Command& command : kCommands) {
    if (words.front() != command.name) continue;
    try {
      return command.run({words.begin() + 1, words.end()});
    } catch (const pamc::cli::UsageError& e) {
      std::cerr << "pamc-cli: " << e.what() << " (see pamc-cli --help)\n";
      return 2;
    } catch (const pamc::core::InputError& e) {
      std::cerr << "pamc-cli: " << e.what() << '\n';
      return 2;
    } catch (const pamc::core::UnobservableError& e) {
      std::cerr << "pamc-cli: " << e.what() << '\n';
      return 3;
    } catch (const std::exception& e) {
      std::cerr << "pamc-cli: " << e.what() << '\n';
      return 1;
    }
  }
  std::cerr << "pamc-cli: unknown command \"" << words.front() << "\" (see pamc-cli --help)\n";
  return 2;
}
