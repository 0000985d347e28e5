// `pickcell serve` as an operator runs it: SIGTERM during a cycle ends it
// safely; no trial is lost and the database is intact.

#include <SQLiteCpp/Database.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <thread>

#include "http_client.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using test::http::verb;

class ServeShutdown : public test::TempDirTest {};

/// Starts the binary; returns its pid and the port it printed.
std::pair<pid_t, unsigned short> start_server(const std::string& db) {
  int out[2];
  EXPECT_EQ(pipe(out), 0);
  const pid_t child = fork();
  if (child == 0) {
    dup2(out[1], STDOUT_FILENO);
    close(out[0]);
    setenv("PICKCELL_ADMIN_PASSWORD", "shutdown-test-pw", 1);
    execl(PICKCELL_BIN, PICKCELL_BIN, "serve", "--port", "0", "--db", db.c_str(), "--speed", "20",
          "--web", PICKCELL_SOURCE_DIR "/web/public", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out[1]);
  FILE* stream = fdopen(out[0], "r");
  char line[512];
  unsigned short port = 0;
  while (port == 0 && fgets(line, sizeof line, stream)) {
    unsigned p = 0;
    if (std::sscanf(line, "pickcell: serving http://127.0.0.1:%u", &p) == 1)
      port = static_cast<unsigned short>(p);
  }
  fclose(stream);
  return {child, port};
}

TEST_F(ServeShutdown, SigtermDuringACycleLosesNoTrialAndLeavesTheDatabaseIntact) {
  const std::string db = file("serve.db").string();
  const auto [pid, port] = start_server(db);
  ASSERT_GT(port, 0) << "the server did not say where it listens";
  test::HttpClient client(port);
  const auto login = client.send(verb::post, "/api/v1/login",
                                 R"({"username": "admin", "password": "shutdown-test-pw"})");
  ASSERT_EQ(login.result_int(), 200);
  const auto auth = test::BrowserSession::from_login(login).headers();
  ASSERT_EQ(client
                .send(verb::post, "/api/v1/cycles",
                      R"({"recipe": "belly-rolling", "trials": 1000})", auth)
                .result_int(),
            202);
  long done = 0;
  for (int i = 0; i < 2000 && done < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    done = json::parse(
        client.send(verb::get, "/api/v1/cell", "", auth).body())["cycle"]["trials_done"];
  }
  ASSERT_GE(done, 3);
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);

  SQLite::Database raw(db);
  EXPECT_EQ(raw.execAndGet("PRAGMA integrity_check").getString(), "ok");
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM trials WHERE state = 'running'").getInt(), 0);
  EXPECT_GE(raw.execAndGet("SELECT count(*) FROM trials WHERE state = 'completed'").getInt(), done);
  // Every completed trial has its three traces.
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM trials t WHERE state = 'completed' AND "
                           "(SELECT count(*) FROM traces WHERE trial_id = t.id) != 3")
                .getInt(),
            0);
  EXPECT_EQ(raw.execAndGet("SELECT end_reason FROM cycles WHERE id = 1").getString(), "stopped");
}

}  // namespace
}  // namespace pickcell
