#pragma once
// The TLS server context for HTTPS and WSS: TLS 1.2 or newer, the PEM
// certificate chain and key of the config's `tls` section.

#include <boost/asio/ssl/context.hpp>
#include <memory>

#include "pickcell/server/server_config.hpp"

namespace pickcell::server {

/// Loads and checks the certificate and key. Throws IoError if a file cannot
/// be read, InvalidInput (naming the /tls field) if it is not a PEM
/// certificate or unencrypted key, or if the key does not match.
std::shared_ptr<boost::asio::ssl::context> make_tls_context(const TlsConfig& tls);

}  // namespace pickcell::server
