#include "pickcell/server/pickcell_server.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/executor_work_guard.hpp>
#include <condition_variable>
#include <cstdlib>
#include <mutex>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/food_recipes.hpp"
#include "pickcell/core/recipe_library.hpp"
#include "pickcell/db/access_store.hpp"
#include "pickcell/server/api/api.hpp"
#include "pickcell/server/auth/authenticator.hpp"
#include "pickcell/server/cell/cell_runtime.hpp"
#include "pickcell/server/cell/stream_pump.hpp"
#include "pickcell/server/http/listener.hpp"
#include "pickcell/server/http/request_dispatcher.hpp"
#include "pickcell/server/http/stream_hub.hpp"
#include "pickcell/server/http/tls_context.hpp"
#include "pickcell/server/plant/mqtt_publisher.hpp"

namespace pickcell::server {

namespace net = boost::asio;

namespace {

/// A new database starts with the shipped recipes. One that has none for this
/// server's cell (a meat line's database the plant now runs a PCB cell on, or
/// one made before the PCB recipes shipped) gets that cell's shipped recipes;
/// a recipe an engineer deleted comes back only if the cell has none left.
void seed_recipes(LockedStore& store, const CellConfig& cell) {
  store.with([&cell](db::TrialStore& s) {
    const auto fits = [&cell](const Recipe& r) {
      return r.tool == cell.tool && r.station == cell.station;
    };
    const auto stored = s.recipes();
    const bool fresh = stored.empty() && s.count_trials() == 0;
    if (!fresh &&
        std::any_of(stored.begin(), stored.end(), [&](const auto& r) { return fits(r.recipe); }))
      return;
    int added = 0;
    // The food recipes are shipped for a food cell only (food_recipes.hpp):
    // a meat or PCB line's catalogue does not fill up with recipes it refuses.
    std::vector<Recipe> shipped = builtin_recipes();
    if (cell_kind_of(cell.tool) == CellKind::kFood) {
      for (Recipe& recipe : food::food_recipes()) shipped.push_back(std::move(recipe));
    }
    for (const Recipe& recipe : shipped) {
      if (!fresh && (!fits(recipe) || s.recipe_by_name(recipe.name))) continue;
      s.save_recipe(recipe);
      ++added;
    }
    if (added > 0)
      spdlog::info("{}: added {} shipped recipes",
                   fresh ? "new database" : "no recipe for this cell", added);
  });
}

/// The first start creates `admin`: the password from PICKCELL_ADMIN_PASSWORD,
/// or a generated one that is printed once.
std::optional<std::string> ensure_admin(db::AccessStore& access) {
  if (access.user_count() > 0) return std::nullopt;
  const char* from_env = std::getenv("PICKCELL_ADMIN_PASSWORD");
  const std::string password = from_env && *from_env ? from_env : random_hex_token().substr(0, 20);
  access.add_user("admin", password, db::Role::kAdmin);
  access.audit({0, "", "pickcell", "user add", "admin", "server", "ok"});
  if (from_env && *from_env) {
    spdlog::info("created user admin with the password from PICKCELL_ADMIN_PASSWORD");
    return std::nullopt;
  }
  return password;
}

std::unique_ptr<StaticFiles> open_web(const std::filesystem::path& web) {
  try {
    return std::make_unique<StaticFiles>(web);
  } catch (const std::exception& e) {
    spdlog::warn("{}; only the API is served", e.what());
    return nullptr;
  }
}

std::shared_ptr<net::ssl::context> open_tls(const ServerConfig& c) {
  return c.tls ? make_tls_context(*c.tls) : nullptr;
}

CellRuntimeOptions cell_options(const ServerConfig& c) {
  CellRuntimeOptions options;
  options.db = c.db;
  options.speed = c.speed;
  options.seed = c.seed;
  options.tool = c.cell.tool;
  options.station = c.cell.station;
  options.devices = c.devices;
  if (c.mqtt) options.outbox_max_rows = c.mqtt->outbox_max_rows;
  return options;
}

}  // namespace

struct PickcellServer::Parts {
  explicit Parts(const ServerConfig& c)
      : tls(open_tls(c)),  // first: a bad certificate stops the start before anything opens
        pool(c.io_threads),
        store(c.db),
        access(c.db, c.fast_password_hashing ? db::PasswordCost::minimum()
                                             : db::PasswordCost::interactive()),
        cell(cell_options(c)),
        auth(access, c.limits.session_ttl_s, c.limits.login_failures_per_minute),
        services{cell,           store,   access, auth, metrics, hub, c.limits.session_ttl_s,
                 tls != nullptr, c.shifts},
        dispatcher(api_router(services), auth, access, open_web(c.web), metrics, c.allowed_origins,
                   c.tls ? "https" : "http"),
        listener(std::make_shared<Listener>(
            pool, net::ip::tcp::endpoint(net::ip::make_address(c.host), c.port), dispatcher, hub,
            c.limits, tls)),
        pump(pool.main(), cell, hub) {}

  std::shared_ptr<net::ssl::context> tls;
  IoPool pool;
  LockedStore store;
  db::AccessStore access;
  CellRuntime cell;
  RequestMetrics metrics;
  StreamHub hub;
  Authenticator auth;
  ApiServices services;
  RequestDispatcher dispatcher;
  std::shared_ptr<Listener> listener;
  StreamPump pump;
  std::unique_ptr<MqttPublisher> publisher;  ///< with the config's mqtt section
  std::optional<std::string> admin_password;
  std::mutex mutex;
  std::condition_variable stopped_cv;
  bool stopping = false;
  bool stopped = false;
};

PickcellServer::PickcellServer(ServerConfig config) : config_(std::move(config)) {
  boost::system::error_code ec;
  net::ip::make_address(config_.host, ec);
  if (ec) throw InvalidInput("host \"" + config_.host + "\" is not an IP address", "/host");
  parts_ = std::make_unique<Parts>(config_);
  if (config_.mqtt) {
    parts_->publisher = std::make_unique<MqttPublisher>(
        *config_.mqtt, read_mqtt_password(*config_.mqtt), config_.db, config_.shifts,
        [&cell = parts_->cell] { return cell.pack_tags(); });
  }
  seed_recipes(parts_->store, config_.cell);
  parts_->admin_password = ensure_admin(parts_->access);
}

PickcellServer::~PickcellServer() { shutdown(2.0); }

void PickcellServer::start() {
  parts_->listener->run();
  parts_->pump.start();
  if (parts_->publisher) parts_->publisher->start();
  // Open streams lose their credential within a second: locked, removed,
  // revoked, logged out or expired, even by the CLI in another process.
  parts_->hub.start_rechecks(
      parts_->pool.main(), std::chrono::milliseconds(250),
      [&auth = parts_->auth](const Principal& principal) { return auth.why_not_valid(principal); });
  parts_->pool.start();
  spdlog::info("pickcell serving {}://{}:{} (simulated {} cell: {} over {}, speed {})",
               config_.tls ? "https" : "http", config_.host, port(), to_string(config_.cell.kind()),
               to_string(config_.cell.tool), to_string(config_.cell.station),
               config_.speed == 0.0 ? std::string("max") : std::to_string(config_.speed));
}

void PickcellServer::shutdown(double grace_s) {
  {
    std::lock_guard lock(parts_->mutex);
    if (parts_->stopping) return;
    parts_->stopping = true;
  }
  spdlog::info("shutting down");
  parts_->listener->stop();
  parts_->cell.shutdown(grace_s);
  if (parts_->publisher) parts_->publisher->stop(grace_s);  // after the last trials are stored
  parts_->pump.stop();
  parts_->hub.stop_rechecks();
  parts_->hub.close_all();
  // Give clients a moment to take their close frames, then stop the I/O.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (parts_->hub.clients() > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  parts_->pool.stop();
  {
    std::lock_guard lock(parts_->mutex);
    parts_->stopped = true;
  }
  parts_->stopped_cv.notify_all();
  spdlog::info("stopped; the database is flushed");
}

void PickcellServer::wait() {
  std::unique_lock lock(parts_->mutex);
  parts_->stopped_cv.wait(lock, [&] { return parts_->stopped; });
}

Response PickcellServer::dispatch(const Request& request, const std::string& remote) {
  return parts_->dispatcher.dispatch(request, remote);
}

std::variant<Principal, Response> PickcellServer::authorize_stream(const Request& request) {
  return parts_->dispatcher.authorize_stream(request);
}

const Router& PickcellServer::router() const { return parts_->dispatcher.router(); }

unsigned short PickcellServer::port() const { return parts_->listener->port(); }
std::optional<MqttPublisherStatus> PickcellServer::mqtt_status() const {
  if (!parts_->publisher) return std::nullopt;
  return parts_->publisher->status();
}

const std::optional<std::string>& PickcellServer::generated_admin_password() const {
  return parts_->admin_password;
}

}  // namespace pickcell::server
