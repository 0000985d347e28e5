// `pickcell user`, `pickcell token` and `pickcell serve`'s bad input, through
// the real binary.

#include <SQLiteCpp/Database.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <vector>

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
  /// A file holding `text` as stdin for a command: " < path".
  std::string stdin_of(const std::string& text) {
    const auto path = file("stdin-" + std::to_string(++inputs_) + ".txt");
    std::ofstream(path) << text;
    return " < " + path.string();
  }
  /// `pickcell user add NAME --role ROLE`, the password piped in.
  test::CliRun add_user(const std::string& name, const std::string& role) {
    return run_cli("user add " + name + " --role " + role + " --db " + db() +
                   stdin_of(name + "-password\n"));
  }

 private:
  int inputs_ = 0;
};

TEST_F(AccessCli, UsersAreAddedListedChangedAndRemoved) {
  ASSERT_EQ(
      run_cli("user add olga --role operator --db " + db() + stdin_of("operator-pw\n")).exit_code,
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
  ASSERT_EQ(run_cli("user set olga --role engineer --lock --db " + db()).exit_code, 0);
  {
    db::AccessStore access(file("a.db"));
    EXPECT_EQ(access.user("olga")->role, db::Role::kEngineer);
    EXPECT_TRUE(access.user("olga")->locked);
  }
  ASSERT_EQ(run_cli("user remove olga --db " + db()).exit_code, 0);
  EXPECT_EQ(run_cli("user remove olga --db " + db()).exit_code, 2);
  SQLite::Database raw(db());
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM audit WHERE remote = 'cli'").getInt(), 4);
}

TEST_F(AccessCli, APasswordIsNeverAnArgument) {
  const auto given = run_cli("user add olga --role operator --password operator-pw --db " + db());
  EXPECT_EQ(given.exit_code, 2);
  EXPECT_THAT(given.output, HasSubstr("--password"));
  EXPECT_EQ(run_cli("user passwd olga --password operator-pw --db " + db()).exit_code, 2);
  // No password on stdin: a clear message, and nothing added.
  for (const std::string& input : {std::string(" < /dev/null"), stdin_of("\n")}) {
    const auto none = run_cli("user add olga --role operator --db " + db() + input);
    EXPECT_EQ(none.exit_code, 2);
    EXPECT_THAT(none.output, HasSubstr("no password given"));
  }
  ASSERT_EQ(add_user("olga", "operator").exit_code, 0);
  const auto passwd = run_cli("user passwd olga --db " + db() + " < /dev/null");
  EXPECT_EQ(passwd.exit_code, 2);
  EXPECT_THAT(passwd.output, HasSubstr("no password given"));
  // One line from a pipe: the line end (also \r\n) is not part of it.
  ASSERT_EQ(run_cli("user passwd olga --db " + db() + stdin_of("windows-pw\r\nmore\n")).exit_code,
            0);
  db::AccessStore access(file("a.db"));
  EXPECT_TRUE(access.check_password("olga", "windows-pw"));
}

TEST_F(AccessCli, TheLastActiveAdminCannotBeRemovedLockedOrDemoted) {
  ASSERT_EQ(add_user("root", "admin").exit_code, 0);
  for (const std::string& change :
       std::vector<std::string>{"remove root", "set root --lock", "set root --role operator"}) {
    const auto refused = run_cli("user " + change + " --db " + db());
    EXPECT_EQ(refused.exit_code, 2) << change;
    EXPECT_THAT(refused.output, HasSubstr("last active admin")) << change;
  }
  {
    db::AccessStore access(file("a.db"));
    EXPECT_EQ(access.user("root")->role, db::Role::kAdmin);
    EXPECT_FALSE(access.user("root")->locked);
  }
  ASSERT_EQ(add_user("ivan", "admin").exit_code, 0);
  EXPECT_EQ(run_cli("user set root --lock --db " + db()).exit_code, 0);
  EXPECT_EQ(run_cli("user remove ivan --db " + db()).exit_code, 2);  // root is locked
  EXPECT_EQ(run_cli("user set root --unlock --db " + db()).exit_code, 0);
  EXPECT_EQ(run_cli("user remove ivan --db " + db()).exit_code, 0);
  EXPECT_EQ(run_cli("user set root --db " + db()).exit_code, 2);  // nothing to change
}

/// `pickcell ARGS` on a new pseudo-terminal, as a person at a terminal runs it.
class OnATerminal {
 public:
  /// `args` split at spaces (no quoting).
  explicit OnATerminal(const std::string& args) {
    std::vector<std::string> words = {PICKCELL_BIN};
    for (std::size_t pos = 0; pos < args.size();) {
      const std::size_t end = std::min(args.find(' ', pos), args.size());
      if (end > pos) words.push_back(args.substr(pos, end - pos));
      pos = end + 1;
    }
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0)
      throw std::runtime_error("no pseudo-terminal");
    const std::string slave_name = ptsname(master_);
    // Kept open here so that the terminal (and its settings) outlive the child.
    slave_ = open(slave_name.c_str(), O_RDWR | O_NOCTTY);
    pid_ = fork();
    if (pid_ == 0) {
      setsid();
      const int tty = open(slave_name.c_str(), O_RDWR);  // the controlling terminal
      dup2(tty, 0);
      dup2(tty, 1);
      dup2(tty, 2);
      execv(PICKCELL_BIN, argv.data());
      _exit(127);
    }
  }
  ~OnATerminal() {
    if (pid_ > 0 && !waited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    close(master_);
    close(slave_);
  }
  /// Reads the terminal until `text` appeared (true) or 10 s passed.
  bool wait_for(const std::string& text) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (output_.find(text, seen_) == std::string::npos) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      read_some(100);
    }
    seen_ = output_.find(text, seen_) + text.size();
    return true;
  }
  void type(const std::string& text) {
    if (write(master_, text.data(), text.size()) != static_cast<ssize_t>(text.size()))
      throw std::runtime_error("cannot type");
  }
  bool echo_on() const {
    termios settings{};
    tcgetattr(slave_, &settings);
    return (settings.c_lflag & ECHO) != 0;
  }
  /// Waits for the child; its wait status. Reads what it printed meanwhile.
  int wait() {
    int status = 0;
    while (waitpid(pid_, &status, WNOHANG) == 0) read_some(20);
    waited_ = true;
    while (read_some(50)) {
    }
    return status;
  }
  pid_t pid() const { return pid_; }
  const std::string& output() const { return output_; }

 private:
  bool read_some(int timeout_ms) {
    pollfd fd{master_, POLLIN, 0};
    if (poll(&fd, 1, timeout_ms) <= 0 || !(fd.revents & POLLIN)) return false;
    char buffer[512];
    const ssize_t n = read(master_, buffer, sizeof buffer);
    if (n <= 0) return false;
    output_.append(buffer, static_cast<std::size_t>(n));
    return true;
  }
  int master_ = -1;
  int slave_ = -1;
  pid_t pid_ = -1;
  bool waited_ = false;
  std::string output_;
  std::size_t seen_ = 0;
};

TEST_F(AccessCli, OnATerminalThePasswordIsAskedTwiceWithoutEcho) {
  OnATerminal terminal("user add olga --role operator --db " + db());
  ASSERT_TRUE(terminal.echo_on());
  ASSERT_TRUE(terminal.wait_for("password: ")) << terminal.output();
  EXPECT_FALSE(terminal.echo_on());
  terminal.type("typed-secret-1\n");
  ASSERT_TRUE(terminal.wait_for("again: ")) << terminal.output();
  EXPECT_FALSE(terminal.echo_on());
  terminal.type("typed-secret-1\n");
  const int status = terminal.wait();
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << terminal.output();
  EXPECT_TRUE(terminal.echo_on());  // given back
  EXPECT_THAT(terminal.output(), HasSubstr("added olga"));
  EXPECT_EQ(terminal.output().find("typed-secret-1"), std::string::npos) << terminal.output();
  db::AccessStore access(file("a.db"));
  EXPECT_TRUE(access.check_password("olga", "typed-secret-1"));
}

TEST_F(AccessCli, OnATerminalTheEchoComesBackOnAMismatchAndOnCtrlC) {
  {
    OnATerminal terminal("user add olga --role operator --db " + db());
    ASSERT_TRUE(terminal.wait_for("password: ")) << terminal.output();
    terminal.type("typed-secret-1\n");
    ASSERT_TRUE(terminal.wait_for("again: ")) << terminal.output();
    terminal.type("typed-secret-2\n");
    const int status = terminal.wait();
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2);
    EXPECT_THAT(terminal.output(), HasSubstr("differ"));
    EXPECT_TRUE(terminal.echo_on());
  }
  {
    OnATerminal terminal("user passwd olga --db " + db());
    ASSERT_TRUE(terminal.wait_for("password: ")) << terminal.output();
    ASSERT_FALSE(terminal.echo_on());
    kill(terminal.pid(), SIGINT);
    const int status = terminal.wait();
    EXPECT_TRUE(WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) != 0));
    EXPECT_TRUE(terminal.echo_on());
  }
  db::AccessStore access(file("a.db"));
  EXPECT_FALSE(access.user("olga"));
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
  const auto role = run_cli("user add olga --role root --db " + db() + stdin_of("operator-pw\n"));
  EXPECT_EQ(role.exit_code, 2);
  EXPECT_THAT(role.output, HasSubstr("root"));
  EXPECT_EQ(run_cli("user add olga --role operator --db " + db() + stdin_of("short\n")).exit_code,
            2);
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
