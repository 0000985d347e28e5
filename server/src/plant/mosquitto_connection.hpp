#pragma once
// One MQTT 5 connection of the cell's publisher to the broker, on libmosquitto
// (Debian libmosquitto-dev), driven by the publisher's own thread (no thread
// of the library's). Why not paho: paho C 1.3.12 reports a PUBACK whose
// reason code is 0x10 "no matching subscribers" as a plain success (its
// onSuccess5 leaves the code 0), so a trial the broker gave to nobody (a
// broker started before the sinks subscribed again) was marked sent and
// lost. libmosquitto hands every PUBACK's reason code to on_publish_v5.
//
// Each connection attempt is a new handle, so nothing of a lost connection
// (its unacknowledged publishes) is sent again behind the outbox's back.

#include <chrono>
#include <string>
#include <vector>

#include "pickcell/server/plant/broker_address.hpp"
#include "pickcell/server/plant/plant_config.hpp"

struct mosquitto;
struct mqtt5__property;

namespace pickcell::server {

/// A PUBACK: the publish's id and the broker's MQTT 5 reason code.
struct PublishAck {
  int mid = 0;
  int reason_code = 0;  ///< 0 success, 0x10 no matching subscribers, >= 0x80 refused
};

class MosquittoConnection {
 public:
  /// The last will (QoS 1, retained) is set on the connection.
  MosquittoConnection(const MqttConfig& config, const std::string& password,
                      const std::string& will_topic, const std::string& will_payload);
  ~MosquittoConnection();
  MosquittoConnection(const MosquittoConnection&) = delete;
  MosquittoConnection& operator=(const MosquittoConnection&) = delete;

  /// Connects and waits up to `timeout` for the CONNACK. Empty when
  /// connected, else why not in words (for the status); `library_text` gets
  /// the library's or OpenSSL's own text, for the log only.
  std::string connect(std::chrono::milliseconds timeout, std::string& library_text);
  bool connected() const { return connected_; }
  /// Queues a QoS 1 publish (sent in order); its id, or -1 when the
  /// connection is gone.
  int publish(const std::string& topic, const std::string& payload, bool retained);
  /// Runs the connection for up to `timeout` (sends what is queued, reads
  /// acknowledgements, keeps it alive). False once it is lost.
  bool loop(std::chrono::milliseconds timeout);
  /// The PUBACKs received since the last call, in the order they came.
  std::vector<PublishAck> take_acks();
  /// A clean DISCONNECT (the will is not sent), after up to `timeout` for
  /// what is queued to go out.
  void disconnect(std::chrono::milliseconds timeout);

 private:
  static void on_connect(struct mosquitto*, void* self, int rc, int flags,
                         const mqtt5__property* props);
  static void on_disconnect(struct mosquitto*, void* self, int rc, const mqtt5__property* props);
  static void on_publish(struct mosquitto*, void* self, int mid, int rc,
                         const mqtt5__property* props);
  static void on_log(struct mosquitto*, void* self, int level, const char* text);
  /// One turn of the connection: waits up to `timeout` for the broker's
  /// socket, reads what came, writes what is queued; a MOSQ_ERR code.
  int service(std::chrono::milliseconds timeout);

  struct mosquitto* mosq_ = nullptr;
  BrokerAddress address_;
  bool connected_ = false;
  bool connack_ = false;
  int connack_rc_ = 0;
  std::string library_text_;
  std::vector<PublishAck> acks_;
};

}  // namespace pickcell::server
