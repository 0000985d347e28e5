// `pickcell drivers check --config F`: the commissioning tool. Connects to
// every real device the config names, takes one reading from each, prints what
// it found, and exits 1 if any device failed (2 for a config it cannot use).
// It never moves anything: valves stay closed and no robot is commanded (a UR
// arm is read over the dashboard and RTDE only; no script is sent).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "pickcell/core/errors.hpp"
#include "pickcell/drivers/device_settings.hpp"
#include "pickcell/drivers/steady_cell_clock.hpp"
#include "pickcell/server/cli_commands.hpp"
#include "pickcell/server/json_file.hpp"

namespace pickcell::cli {
namespace {

/// One device's line: what it is and what was found, or why it failed.
struct Finding {
  std::string device;
  std::string kind;
  bool ok = true;
  std::string detail;
  nlohmann::json facts;  ///< what --json adds besides the detail (null: nothing)
};

std::string kpa_list(const std::vector<float>& pa) {
  std::ostringstream out;
  out.precision(2);
  out << std::fixed;
  for (std::size_t i = 0; i < pa.size(); ++i) out << (i ? " / " : "") << pa[i] / 1000.0f;
  out << " kPa";
  return out.str();
}

/// How long the RTDE rate is measured over.
constexpr double kRtdeWindowS = 0.5;
/// How many of the last RTDE packages the ur-io vacuum's range is taken over.
constexpr std::size_t kVacuumPackages = 10;

std::string_view program_word(drivers::ur::DashboardProgramState s) {
  switch (s) {
    case drivers::ur::DashboardProgramState::kPlaying:
      return "PLAYING";
    case drivers::ur::DashboardProgramState::kPaused:
      return "PAUSED";
    case drivers::ur::DashboardProgramState::kStopped:
      return "STOPPED";
  }
  return "STOPPED";
}

/// The UR arm over its dashboard and RTDE, and the ur-io vacuum's analog
/// inputs from the same stream. Reads only: no script, no output written.
void check_ur(const drivers::DeviceSettings& s, std::vector<Finding>& out) {
  namespace ur = drivers::ur;
  const ur::UrArmConfig& c = *s.robot;
  Finding robot{"robot", "ur", true, "", nlohmann::json::object()};
  std::optional<Finding> vacuum;
  if (s.ur_io_vacuum) vacuum = Finding{"vacuum", "ur-io", false, "", nlohmann::json::object()};
  std::vector<std::string> problems;
  try {
    ur::DashboardClient dashboard(c.dashboard);
    dashboard.connect();
    const ur::DashboardRobotMode mode = dashboard.robot_mode();
    const ur::DashboardSafetyStatus safety = dashboard.safety_status();
    const ur::DashboardProgram program = dashboard.program_state();
    const bool remote = dashboard.is_in_remote_control();
    dashboard.disconnect();
    robot.facts["robot_mode"] = std::string(to_string(mode));
    robot.facts["safety_mode"] = std::string(to_string(safety));
    robot.facts["remote_control"] = remote;
    robot.facts["program_state"] = std::string(program_word(program.state));
    if (mode != ur::DashboardRobotMode::kRunning)
      problems.push_back("the arm is " + std::string(to_string(mode)) +
                         ": power it on and release the brakes at the teach pendant");
    if (safety != ur::DashboardSafetyStatus::kNormal &&
        safety != ur::DashboardSafetyStatus::kReduced)
      problems.push_back("the arm is in " + std::string(plain_words(safety)) +
                         ": clear it at the teach pendant after inspecting the cell");
    if (!remote)
      problems.push_back(
          "the arm is in local control: switch it to remote control at the "
          "teach pendant");

    ur::RtdeClient rtde(c.rtde);
    rtde.connect();
    const ur::UrControllerVersion v = rtde.controller_version();
    const std::string version = std::to_string(v.major) + "." + std::to_string(v.minor) + "." +
                                std::to_string(v.bugfix) + "." + std::to_string(v.build);
    robot.facts["controller_version"] = version;
    rtde.start();
    std::this_thread::sleep_for(std::chrono::duration<double>(kRtdeWindowS));
    std::vector<ur::UrState> states;
    rtde.drain(states);
    (void)rtde.pause();
    const bool lost = rtde.lost();
    const std::string lost_reason = rtde.lost_reason();
    rtde.disconnect();
    if (lost) throw IoError("RTDE link lost: " + lost_reason);
    if (states.size() < 2) throw IoError("the controller streamed no RTDE data");
    const double span_s =
        std::chrono::duration<double>(states.back().arrival - states.front().arrival).count();
    const double rate_hz = span_s > 0.0 ? static_cast<double>(states.size() - 1) / span_s : 0.0;
    robot.facts["rtde_rate_hz"] = rate_hz;
    robot.facts["rtde_rate_set_hz"] = c.rtde.frequency_hz;
    if (rate_hz < 0.9 * c.rtde.frequency_hz)
      problems.push_back("RTDE streams at " + std::to_string(static_cast<int>(rate_hz)) +
                         " Hz, not the " + std::to_string(static_cast<int>(c.rtde.frequency_hz)) +
                         " Hz set");
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.1f", rate_hz);
    robot.detail = "URControl " + version + " at " + c.rtde.host + "; robot mode " +
                   std::string(to_string(mode)) + ", safety " + std::string(to_string(safety)) +
                   ", " + (remote ? "remote" : "local") + " control, program " +
                   std::string(program_word(program.state)) + "; RTDE " + rate + " Hz measured (" +
                   std::to_string(static_cast<int>(c.rtde.frequency_hz)) + " Hz set)";
    if (vacuum) {
      // The last few packages, not one: a loose wire or a floating input
      // shows as a spread between the lowest and highest reading.
      const std::size_t n = std::min(kVacuumPackages, states.size());
      const std::vector<float> pa = ur::cup_vacuum_pa(*s.ur_io_vacuum, states.back());
      std::vector<float> lo = pa, hi = pa;
      for (std::size_t i = states.size() - n; i < states.size(); ++i) {
        const std::vector<float> p = ur::cup_vacuum_pa(*s.ur_io_vacuum, states[i]);
        for (std::size_t k = 0; k < p.size() && k < lo.size(); ++k) {
          lo[k] = std::min(lo[k], p[k]);
          hi[k] = std::max(hi[k], p[k]);
        }
      }
      vacuum->ok = true;
      vacuum->facts["vacuum_pa"] = pa;
      vacuum->facts["vacuum_min_pa"] = lo;
      vacuum->facts["vacuum_max_pa"] = hi;
      vacuum->facts["packages"] = n;
      vacuum->facts["sensors"] = s.ur_io_vacuum->sensors;
      vacuum->detail = std::to_string(pa.size()) + " cups on the arm's analog inputs at " + rate +
                       " Hz; vacuum " + kpa_list(pa) + ", over the last " + std::to_string(n) +
                       " packages min " + kpa_list(lo) + ", max " + kpa_list(hi) +
                       " (valves left closed)";
    }
  } catch (const Error& e) {
    problems.push_back(e.what());
    if (vacuum)
      vacuum->detail = std::string("no reading: the robot's RTDE link failed (") + e.what() + ")";
  }
  if (!problems.empty()) {
    robot.ok = false;
    std::string why;
    for (const std::string& p : problems) why += (why.empty() ? "" : "; ") + p;
    robot.detail = why + (robot.detail.empty() ? "" : " [" + robot.detail + "]");
  }
  out.push_back(std::move(robot));
  if (vacuum) out.push_back(std::move(*vacuum));
}

/// Configures and activates `component`, runs `probe`, and always deactivates.
template <typename C, typename Probe>
Finding check(const std::string& device, const std::string& kind, C& component, Probe probe) {
  Finding f{device, kind, true, "", nullptr};
  try {
    component.configure();
    component.activate();
    f.detail = probe();
    if (component.state() == LifecycleState::kError) {
      f.ok = false;
      f.detail = component.status().message;
    }
  } catch (const Error& e) {
    f.ok = false;
    f.detail = e.what();
  }
  if (component.active()) component.deactivate();
  return f;
}

std::vector<Finding> check_devices(const drivers::DeviceSettings& s) {
  drivers::SteadyCellClock clock;
  std::vector<Finding> out;
  for (const auto& [device, kind] : s.kinds)
    if (kind == "sim") out.push_back({device, kind, true, "simulated", nullptr});
  if (s.robot) check_ur(s, out);
  if (s.vacuum) {
    drivers::IolinkVacuum vacuum(*s.vacuum, [&clock] { return clock.now_s(); });
    out.push_back(check("vacuum", "iolink-modbus", vacuum, [&] {
      std::this_thread::sleep_for(std::chrono::duration<double>(3.0 / s.vacuum->poll_rate_hz));
      std::vector<VacuumSample> samples;
      if (vacuum.drain_samples(samples) != PortStatus::kOk)
        throw IoError("the ejectors report a fault (a red status light) or the master stopped");
      std::vector<float> last(vacuum.cup_count(), 0.0f);
      for (const VacuumSample& x : samples) last.at(x.cup) = x.vacuum_pa;
      return std::to_string(vacuum.cup_count()) + " ejectors on " + s.vacuum->host + ":" +
             std::to_string(s.vacuum->port) + ", " + std::to_string(samples.size()) +
             " samples at " + std::to_string(static_cast<int>(s.vacuum->poll_rate_hz)) +
             " Hz; vacuum " + kpa_list(last) + " (valves left closed)";
    }));
  }
  if (s.cup_sensor) {
    drivers::SerialChamberSensor sensor(*s.cup_sensor, clock);
    out.push_back(check("cup_sensor", "smart-cup-serial", sensor, [&] {
      const ChamberReading r = sensor.read();
      if (r.status != PortStatus::kOk)
        throw IoError("no fresh reading (" + std::string(to_string(r.status)) + ")");
      const drivers::SerialLinkCounters c = sensor.counters();
      return std::to_string(sensor.chamber_count()) + " chambers on " + s.cup_sensor->device +
             " at " + std::to_string(s.cup_sensor->baud) + " baud; " + std::to_string(c.lines) +
             " lines, " + std::to_string(c.rejected + c.overlong) + " rejected; vacuum " +
             kpa_list(r.vacuum_pa);
    }));
  }
  if (s.color_camera) {
    drivers::GenicamColorCamera camera(*s.color_camera, clock);
    out.push_back(check("color_camera", "genicam", camera, [&] {
      const ColorFrame f = camera.capture();
      if (f.status != PortStatus::kOk)
        throw IoError("no frame (" + std::string(to_string(f.status)) + ")");
      return camera.description() + "; a frame of " + std::to_string(f.bgr.cols) + "x" +
             std::to_string(f.bgr.rows);
    }));
  }
  if (s.conveyor) {
    drivers::ModbusEncoderConveyor belt(*s.conveyor, clock);
    out.push_back(check("conveyor", "modbus-encoder", belt, [&] {
      // Over a quarter of a second: the count and the speed the belt shows.
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      const ConveyorReading r = belt.read();
      if (r.status != PortStatus::kOk)
        throw IoError("no fresh count (" + std::string(to_string(r.status)) + ")");
      char speed[64];
      std::snprintf(speed, sizeof speed, "%.1f mm/s", 1000.0 * r.speed_m_per_s);
      return "an encoder on " + s.conveyor->host + ":" + std::to_string(s.conveyor->port) +
             ", registers " + std::to_string(s.conveyor->count_register) + "-" +
             std::to_string(s.conveyor->count_register + 1) + "; " +
             std::to_string(r.encoder_count) + " pulses in 0.25 s, belt " + speed;
    }));
  }
  if (s.camera) {
    drivers::FolderCloudCamera camera(*s.camera, clock);
    out.push_back(check("camera", "folder", camera, [&] {
      return "watching " + s.camera->folder.string() + " for .ply and .pcd scans";
    }));
  }
  return out;
}

struct DriversCheckOptions {
  std::string config;
  bool json = false;
};

int run_check(const DriversCheckOptions& options) {
  drivers::DeviceSettings settings;
  try {
    const nlohmann::json root = read_json_file(options.config, "the config file");
    if (!root.is_object()) throw InvalidInput("the config file must be a JSON object");
    if (root.contains("drivers")) settings = drivers::parse_device_settings(root["drivers"]);
  } catch (const Error& e) {
    std::cerr << "pickcell drivers check: " << e.what() << "\n";
    return kExitBadInput;
  }
  const std::vector<Finding> findings = check_devices(settings);
  bool all_ok = true;
  nlohmann::json out = nlohmann::json::array();
  for (const Finding& f : findings) {
    all_ok = all_ok && f.ok;
    if (options.json) {
      nlohmann::json j = {
          {"device", f.device}, {"kind", f.kind}, {"ok", f.ok}, {"detail", f.detail}};
      if (!f.facts.is_null()) j["facts"] = f.facts;
      out.push_back(std::move(j));
    } else {
      std::printf("%-13s %-17s %-6s %s\n", f.device.c_str(), f.kind.c_str(), f.ok ? "ok" : "FAILED",
                  f.detail.c_str());
    }
  }
  if (options.json) std::cout << out.dump(2) << "\n";
  return all_ok ? 0 : 1;
}

}  // namespace

CommandRunner add_drivers_command(CLI::App& app) {
  auto options = std::make_shared<DriversCheckOptions>();
  CLI::App* drivers = app.add_subcommand("drivers", "Commission the cell's devices");
  drivers->require_subcommand(1);
  CLI::App* check = drivers->add_subcommand(
      "check",
      "Connect to every real device in the config, read each once, print what was found; "
      "exit 1 if any failed");
  check->add_option("--config", options->config, "JSON config file with a drivers section")
      ->required();
  check->add_flag("--json", options->json, "Print the findings as JSON");
  return [options] { return run_check(*options); };
}

}  // namespace pickcell::cli
