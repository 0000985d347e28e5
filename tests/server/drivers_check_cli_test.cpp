// `pickcell drivers check` against the fake device peers: what it prints and
// how it exits, and the config refusals it shares with `pickcell serve`.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "fakes/iolink/fake_iolink_master.hpp"
#include "fakes/smart_cup/fake_smart_cup_firmware.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/drivers/device_settings.hpp"
#include "pickcell/server/server_config.hpp"

namespace pickcell {
namespace {

using test::run_cli;

std::filesystem::path write_config(const nlohmann::json& config, const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("pickcell-drivers-" + std::to_string(::getpid()) + "-" + name + ".json");
  std::ofstream(path) << config.dump();
  return path;
}

TEST(DriversCheck, FindsEveryFakeDeviceAndSaysWhatItRead) {
  fakes::FakeIolinkMaster master({1, 2, 3});
  master.set_seal_pa(1, 0.0);
  fakes::FakeSmartCupFirmware cup;
  cup.set_pressures({101325.0 - 100.0, 101325.0 - 200.0, 101325.0, 101325.0});
  const auto scans =
      std::filesystem::temp_directory_path() / ("pickcell-scans-" + std::to_string(::getpid()));
  std::filesystem::create_directories(scans);
  const nlohmann::json config = {
      {"drivers",
       {{"robot", "sim"},
        {"vacuum",
         {{"kind", "iolink-modbus"},
          {"host", "127.0.0.1"},
          {"port", master.tcp_port()},
          {"ports", {1, 2, 3}}}},
        {"cup_sensor", {{"kind", "smart-cup-serial"}, {"device", cup.device_path()}}},
        {"camera", {{"kind", "folder"}, {"folder", scans.string()}}}}}};
  const auto path = write_config(config, "ok");
  const auto run = run_cli("drivers check --config " + path.string() + " --json", "timeout 60 ");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto findings = nlohmann::json::parse(run.output);
  std::map<std::string, nlohmann::json> by_device;
  for (const auto& f : findings) by_device[f["device"]] = f;
  EXPECT_TRUE(by_device.at("vacuum")["ok"].get<bool>());
  EXPECT_NE(by_device.at("vacuum")["detail"].get<std::string>().find("3 ejectors"),
            std::string::npos);
  EXPECT_NE(
      by_device.at("cup_sensor")["detail"].get<std::string>().find("0.10 / 0.20 / 0.00 / 0.00 kPa"),
      std::string::npos)
      << by_device.at("cup_sensor")["detail"];
  EXPECT_TRUE(by_device.at("camera")["ok"].get<bool>());
  EXPECT_EQ(by_device.at("robot")["kind"], "sim");
  EXPECT_FALSE(master.vacuum_on(1));  // the check never opens a valve
  std::filesystem::remove(path);
  std::filesystem::remove_all(scans);
}

TEST(DriversCheck, ADeviceThatIsNotThereFailsTheCheckWithItsReason) {
  int closed_port = 0;
  {
    fakes::FakeIolinkMaster gone({1});
    closed_port = gone.tcp_port();
  }
  const nlohmann::json config = {
      {"drivers",
       {{"vacuum",
         {{"kind", "iolink-modbus"},
          {"port", closed_port},
          {"ports", {1}},
          {"response_timeout_s", 0.05}}},
        {"cup_sensor", {{"kind", "smart-cup-serial"}, {"device", "/nonexistent/ttyACM7"}}}}}};
  const auto path = write_config(config, "fail");
  const auto run = run_cli("drivers check --config " + path.string(), "timeout 60 ");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("FAILED"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("cannot reach the IO-Link master"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("/nonexistent/ttyACM7"), std::string::npos) << run.output;
  std::filesystem::remove(path);
}

TEST(DriversCheck, ABadDriversSectionIsRefusedByPointerWithExit2) {
  const auto bad_kind = write_config({{"drivers", {{"vacuum", {{"kind", "festo-vtem"}}}}}}, "kind");
  auto run = run_cli("drivers check --config " + bad_kind.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("/drivers/vacuum/kind"), std::string::npos) << run.output;
  const auto bad_field = write_config(
      {{"drivers", {{"vacuum", {{"kind", "iolink-modbus"}, {"ports", {1, 9}}}}}}}, "field");
  run = run_cli("drivers check --config " + bad_field.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("/drivers/vacuum/ports/1"), std::string::npos) << run.output;
  std::filesystem::remove(bad_kind);
  std::filesystem::remove(bad_field);
}

TEST(DriversCheck, TheConfigKeepsARealDeviceForTheCellToSayWhetherItRunsOnIt) {
  // The config checks each device as drivers check does; which ones a cell
  // runs on is the runtime's to say (tests/server/cell_devices_test.cpp).
  server::ServerConfig config;
  server::apply_config_json(
      nlohmann::json::parse(R"({"drivers": {"cup_sensor": {"kind": "smart-cup-serial"}}})"),
      config);
  ASSERT_TRUE(config.devices);
  EXPECT_EQ(config.devices->kinds.at("cup_sensor"), "smart-cup-serial");
  EXPECT_TRUE(config.devices->any_real());
  server::apply_config_json(
      nlohmann::json::parse(R"({"drivers": {"robot": "sim", "cup_sensor": "sim"}})"), config);
  ASSERT_TRUE(config.devices);
  EXPECT_FALSE(config.devices->any_real());
}

}  // namespace
}  // namespace pickcell
