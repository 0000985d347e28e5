#include "mosquitto_connection.hpp"

#include <mosquitto.h>
#include <poll.h>

#include <cerrno>
#include <cstring>
#include <mutex>

#include "pickcell/core/errors.hpp"
#include "pickcell/server/plant/tls_failure.hpp"

namespace pickcell::server {

namespace {

constexpr int kQos = 1;
constexpr int kKeepAliveS = 10;
/// Publishes the library sends before waiting for PUBACKs; the broker's
/// receive maximum (its CONNACK) lowers it.
constexpr int kSendMaximum = 1000;

/// The broker's refusal (MQTT 5 CONNACK reason codes) in words.
std::string connack_failure(int rc) {
  switch (rc) {
    case 132:
      return "the broker refused the protocol version";
    case 133:
      return "the broker refused the client id";
    case 136:
    case 137:
      return "the broker is unavailable";
    case 134:
      return "the broker refused the user name or password";
    case 135:
      return "the broker refused the connection: not authorized (check the user name and "
             "password)";
    default:
      return "the broker refused the connection (MQTT reason code " + std::to_string(rc) + ")";
  }
}

/// What a TLS failure means, in words (the library's own text goes to the
/// log only).
std::string tls_failure(const std::string& library_text) {
  switch (classify_tls_failure(library_text)) {
    case TlsFailure::kUntrusted:
      return "the TLS handshake failed: the broker's certificate is not trusted (it is not "
             "signed by the CA in ca_file, or not issued for this host)";
    case TlsFailure::kNotTls:
      return "the TLS handshake failed: the broker does not speak TLS on that port";
    case TlsFailure::kClosedInHandshake:
      return "the TLS handshake failed: the port closed the connection in it " +
             std::string(kPlainListenerHint);
    case TlsFailure::kOther:
      break;
  }
  return "the TLS handshake failed";
}

void init_library_once() {
  static std::once_flag once;
  std::call_once(once, [] { mosquitto_lib_init(); });
}

}  // namespace

MosquittoConnection::MosquittoConnection(const MqttConfig& config, const std::string& password,
                                         const std::string& will_topic,
                                         const std::string& will_payload) {
  init_library_once();
  address_ = broker_address(config.uri);
  mosq_ = mosquitto_new(config.client_id.c_str(), /*clean_start=*/true, this);
  if (mosq_ == nullptr) throw IoError("mqtt: cannot create a client (out of memory)");
  mosquitto_int_option(mosq_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V5);
  // Small QoS 1 messages: without it Nagle meets delayed ACKs (40 ms).
  mosquitto_int_option(mosq_, MOSQ_OPT_TCP_NODELAY, 1);
  mosquitto_int_option(mosq_, MOSQ_OPT_SEND_MAXIMUM, kSendMaximum);
  mosquitto_will_set_v5(mosq_, will_topic.c_str(), static_cast<int>(will_payload.size()),
                        will_payload.data(), kQos, /*retain=*/true, nullptr);
  if (!config.username.empty())
    mosquitto_username_pw_set(mosq_, config.username.c_str(), password.c_str());
  if (config.tls()) {
    if (!config.ca_file.empty()) {
      mosquitto_tls_set(mosq_, config.ca_file.c_str(), nullptr, nullptr, nullptr, nullptr);
    } else {
      mosquitto_int_option(mosq_, MOSQ_OPT_TLS_USE_OS_CERTS, 1);
    }
    // The certificate and the host name are checked (tls_insecure stays off).
    mosquitto_tls_opts_set(mosq_, 1 /* SSL_VERIFY_PEER */, nullptr, nullptr);
  }
  mosquitto_connect_v5_callback_set(mosq_, &MosquittoConnection::on_connect);
  mosquitto_disconnect_v5_callback_set(mosq_, &MosquittoConnection::on_disconnect);
  mosquitto_publish_v5_callback_set(mosq_, &MosquittoConnection::on_publish);
  mosquitto_log_callback_set(mosq_, &MosquittoConnection::on_log);
}

MosquittoConnection::~MosquittoConnection() {
  if (mosq_ != nullptr) mosquitto_destroy(mosq_);
}

void MosquittoConnection::on_connect(struct mosquitto*, void* self, int rc, int,
                                     const mqtt5__property*) {
  auto* c = static_cast<MosquittoConnection*>(self);
  c->connack_ = true;
  c->connack_rc_ = rc;
  c->connected_ = rc == 0;
}

void MosquittoConnection::on_disconnect(struct mosquitto*, void* self, int,
                                        const mqtt5__property*) {
  static_cast<MosquittoConnection*>(self)->connected_ = false;
}

void MosquittoConnection::on_publish(struct mosquitto*, void* self, int mid, int rc,
                                     const mqtt5__property*) {
  static_cast<MosquittoConnection*>(self)->acks_.push_back({mid, rc});
}

void MosquittoConnection::on_log(struct mosquitto*, void* self, int level, const char* text) {
  // OpenSSL's errors and the host name check come as error lines.
  auto* c = static_cast<MosquittoConnection*>(self);
  if ((level & (MOSQ_LOG_ERR | MOSQ_LOG_WARNING)) != 0 && text != nullptr &&
      c->library_text_.size() < 1000)
    c->library_text_ += (c->library_text_.empty() ? "" : "; ") + std::string(text);
}

std::string MosquittoConnection::connect(std::chrono::milliseconds timeout,
                                         std::string& library_text) {
  library_text_.clear();
  connack_ = false;
  connected_ = false;
  int rc = mosquitto_connect_bind_async(mosq_, address_.host.c_str(), address_.port, kKeepAliveS,
                                        nullptr);
  const auto end = std::chrono::steady_clock::now() + timeout;
  while ((rc == MOSQ_ERR_SUCCESS || rc == MOSQ_ERR_CONN_PENDING) && !connack_ &&
         std::chrono::steady_clock::now() < end)
    rc = mosquitto_loop(mosq_, 50, 1);
  library_text = library_text_;
  if (connack_) return connected_ ? "" : connack_failure(connack_rc_);
  if (rc == MOSQ_ERR_TLS || library_text_.find("OpenSSL") != std::string::npos ||
      library_text_.find("host name verification") != std::string::npos)
    return tls_failure(library_text_);
  if (rc == MOSQ_ERR_EAI) return "no connection (the broker's host name does not resolve)";
  if (rc == MOSQ_ERR_ERRNO && library_text.empty()) library_text = std::strerror(errno);
  // Neither a CONNACK nor a word from OpenSSL (a plain listener closes on a
  // TLS hello without an alert): whether anything listens tells them apart.
  return "no connection: " + silent_connect_failure(address_, std::chrono::seconds(1));
}

int MosquittoConnection::publish(const std::string& topic, const std::string& payload,
                                 bool retained) {
  if (!connected_) return -1;
  int mid = 0;
  const int rc = mosquitto_publish_v5(mosq_, &mid, topic.c_str(), static_cast<int>(payload.size()),
                                      payload.data(), kQos, retained, nullptr);
  if (rc != MOSQ_ERR_SUCCESS) {
    connected_ = false;
    return -1;
  }
  return mid;
}

bool MosquittoConnection::loop(std::chrono::milliseconds timeout) {
  if (!connected_) return false;
  if (service(timeout) != MOSQ_ERR_SUCCESS) connected_ = false;
  return connected_;
}

int MosquittoConnection::service(std::chrono::milliseconds timeout) {
  // Not mosquitto_loop: it also waits on a socket pair that every publish
  // writes a byte to (to wake a loop on another thread) and reads one byte a
  // call, so after N publishes its next N calls returned at once, and the
  // publisher turned its whole loop once a trial. This thread publishes and
  // loops itself, so it polls the broker's socket alone, the use
  // libmosquitto documents for mosquitto_loop_read/_write/_misc. (The pair's
  // bytes are never read: once its buffer is full, a publish's wake-up byte
  // is refused and ignored by the library.)
  const int fd = mosquitto_socket(mosq_);
  if (fd < 0) return MOSQ_ERR_NO_CONN;
  pollfd watch{fd, static_cast<short>(POLLIN | (mosquitto_want_write(mosq_) ? POLLOUT : 0)), 0};
  const int ready = ::poll(&watch, 1, static_cast<int>(timeout.count()));
  if (ready < 0) return errno == EINTR ? MOSQ_ERR_SUCCESS : MOSQ_ERR_ERRNO;
  int rc = MOSQ_ERR_SUCCESS;
  // Every packet that came (the library reads as many as it has in flight).
  if (ready > 0 && (watch.revents & (POLLIN | POLLERR | POLLHUP)) != 0)
    rc = mosquitto_loop_read(mosq_, 1);
  if (rc == MOSQ_ERR_SUCCESS && mosquitto_socket(mosq_) >= 0 && mosquitto_want_write(mosq_))
    rc = mosquitto_loop_write(mosq_, 1);
  if (rc == MOSQ_ERR_SUCCESS) rc = mosquitto_loop_misc(mosq_);  // the keep-alive
  return rc;
}

std::vector<PublishAck> MosquittoConnection::take_acks() {
  std::vector<PublishAck> out;
  out.swap(acks_);
  return out;
}

void MosquittoConnection::disconnect(std::chrono::milliseconds timeout) {
  if (!connected_) return;
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (mosquitto_want_write(mosq_) && std::chrono::steady_clock::now() < end &&
         service(std::chrono::milliseconds(20)) == MOSQ_ERR_SUCCESS) {
  }
  mosquitto_disconnect_v5(mosq_, 0, nullptr);
  // The DISCONNECT goes out on the next write; the broker then closes.
  while (std::chrono::steady_clock::now() < end &&
         service(std::chrono::milliseconds(20)) == MOSQ_ERR_SUCCESS) {
  }
  connected_ = false;
}

}  // namespace pickcell::server
