#include "pickcell/server/plant/tls_failure.hpp"

namespace pickcell::server {

TlsFailure classify_tls_failure(std::string_view text) {
  const auto has = [text](std::string_view what) { return text.find(what) != text.npos; };
  // OpenSSL's verify errors ("certificate verify failed", "unable to get
  // local issuer certificate") and libmosquitto's own host name check.
  if (has("certificate verify failed") || has("unable to get") ||
      has("host name verification failed"))
    return TlsFailure::kUntrusted;
  // A plain MQTT listener's bytes read as a TLS record.
  if (has("wrong version number") || has("packet length too long")) return TlsFailure::kNotTls;
  if (has("unexpected eof while reading")) return TlsFailure::kClosedInHandshake;
  return TlsFailure::kOther;
}

}  // namespace pickcell::server
