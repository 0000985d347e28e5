#pragma once
// What a TLS library's failure text means, for the plant's two MQTT clients
// (the cell's publisher on libmosquitto, the sink on paho; both OpenSSL
// underneath). The library's own text goes to the debug log only; each
// client words the kind for its own settings (ca_file, --mqtt-ca).

#include <string_view>

namespace pickcell::server {

/// Why a TLS handshake failed, as far as an operator can act on it.
enum class TlsFailure {
  kUntrusted,  ///< the broker's certificate: not signed by the CA given, or not for this host
  kNotTls,     ///< the broker does not speak TLS on that port
  /// The peer closed the connection in the handshake, with no TLS alert:
  /// what a plain MQTT listener does with a TLS hello.
  kClosedInHandshake,
  kOther,  ///< anything else the library said
};

/// What both clients add when the TLS peer looks like a plain listener (it
/// closed in the handshake, or accepted and never answered it).
inline constexpr std::string_view kPlainListenerHint =
    "(is it a plain MQTT listener? use tcp:// for it)";

/// Classifies OpenSSL's text, as the client library passed it on.
TlsFailure classify_tls_failure(std::string_view library_text);

}  // namespace pickcell::server
