// `pickcell user`, `pickcell token` and `pickcell serve`'s bad input, through
// the real binary.

#include <SQLiteCpp/Database.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "cli_run.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/db/access_store.hpp"
#include "pickcell/server/server_config.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

using test::run_cli;
using ::testing::HasSubstr;

class AccessCli : public test::TempDirTest {
 protected:
  std::string db() const { return file("a.db").string(); }
};

TEST_F(AccessCli, UsersAreAddedListedChangedAndRemoved) {
  ASSERT_EQ(run_cli("user add olga --role operator --password operator-pw --db " + db()).exit_code,
            0);
  const auto list = run_cli("user list --db " + db());
  ASSERT_EQ(list.exit_code, 0);
  EXPECT_THAT(list.output, HasSubstr("olga"));
  EXPECT_THAT(list.output, HasSubstr("operator"));
  // The password from stdin, as a script would give it.
  EXPECT_EQ(system(("echo new-password-2 | " PICKCELL_BIN " user passwd olga --db " + db() +
                    " > /dev/null")
                       .c_str()),
            0);
  {
    db::AccessStore access(file("a.db"));
    EXPECT_TRUE(access.check_password("olga", "new-password-2"));
  }
  ASSERT_EQ(run_cli("user remove olga --db " + db()).exit_code, 0);
  EXPECT_EQ(run_cli("user remove olga --db " + db()).exit_code, 2);
  SQLite::Database raw(db());
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM audit WHERE remote = 'cli'").getInt(), 3);
}

TEST_F(AccessCli, TokenCreatePrintsTheSecretLastAndRevokeEndsIt) {
  const auto created = run_cli("token create --name mes-line-3 --role mes --db " + db());
  ASSERT_EQ(created.exit_code, 0) << created.output;
  std::string out = created.output;
  while (!out.empty() && out.back() == '\n') out.pop_back();
  const std::string secret = out.substr(out.rfind('\n') + 1);
  EXPECT_EQ(secret.rfind("pct_", 0), 0u) << created.output;
  {
    db::AccessStore access(file("a.db"));
    EXPECT_EQ(access.token_for_secret(secret)->role, db::Role::kMes);
  }
  EXPECT_THAT(run_cli("token list --db " + db()).output, HasSubstr("mes-line-3"));
  ASSERT_EQ(run_cli("token revoke mes-line-3 --db " + db()).exit_code, 0);
  db::AccessStore access(file("a.db"));
  EXPECT_FALSE(access.token_for_secret(secret));
}

TEST_F(AccessCli, BadInputExitsTwoWithAMessage) {
  const auto role = run_cli("user add olga --role root --password operator-pw --db " + db());
  EXPECT_EQ(role.exit_code, 2);
  EXPECT_THAT(role.output, HasSubstr("root"));
  EXPECT_EQ(run_cli("user add olga --role operator --password short --db " + db()).exit_code, 2);
  EXPECT_EQ(run_cli("token create --name t --role boss --db " + db()).exit_code, 2);
  EXPECT_EQ(run_cli("user list --db " + file("missing.db").string()).exit_code, 2);
  EXPECT_EQ(run_cli("serve --speed fast --db " + db()).exit_code, 2);
  const auto config = file("bad.json").string();
  std::ofstream(config) << R"({"limits": {"body_limit_bytes": 10}})";
  const auto bad = run_cli("serve --config " + config + " --db " + db());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.output, HasSubstr("/limits/body_limit_bytes"));
}

TEST(ServerConfig, TheFileIsCheckedFieldByField) {
  server::ServerConfig config;
  server::apply_config_json(nlohmann::json::parse(R"({"port": 9000, "speed": "max",
      "limits": {"read_timeout_s": 2, "ws_queue_frames": 32}, "allowed_origins": ["https://hmi"]})"),
                            config);
  EXPECT_EQ(config.port, 9000);
  EXPECT_EQ(config.speed, 0.0);
  EXPECT_EQ(config.limits.read_timeout_s, 2.0);
  EXPECT_EQ(config.limits.ws_queue_frames, 32u);
  EXPECT_EQ(config.allowed_origins.front(), "https://hmi");
  auto field_of = [](const char* text) {
    server::ServerConfig c;
    try {
      server::apply_config_json(nlohmann::json::parse(text), c);
    } catch (const InvalidInput& e) {
      return e.field();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(field_of(R"({"colour": 1})"), "/colour");
  EXPECT_EQ(field_of(R"({"port": 70000})"), "/port");
  EXPECT_EQ(field_of(R"({"drivers": {"robot": "ur10e"}})"), "/drivers/robot");
  EXPECT_EQ(field_of(R"({"limits": {"max_connections": 0}})"), "/limits/max_connections");
}

}  // namespace
}  // namespace pickcell
