#include "pickcell/server/http/tls_context.hpp"

#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>

#include <fstream>

#include "pickcell/core/errors.hpp"

namespace pickcell::server {

namespace ssl = boost::asio::ssl;

namespace {

void require_readable(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec) || !std::ifstream(path))
    throw IoError(path.string() + ": cannot read the TLS " + what);
}

}  // namespace

std::shared_ptr<ssl::context> make_tls_context(const TlsConfig& tls) {
  require_readable(tls.cert_file, "certificate (/tls/cert_file)");
  require_readable(tls.key_file, "key (/tls/key_file)");
  auto context = std::make_shared<ssl::context>(ssl::context::tls_server);
  context->set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 |
                       ssl::context::no_sslv3 | ssl::context::single_dh_use);
  SSL_CTX_set_min_proto_version(context->native_handle(), TLS1_2_VERSION);
  // An encrypted key would make OpenSSL ask for its pass phrase on the
  // terminal; with an empty one it is refused instead.
  context->set_password_callback(
      [](std::size_t, ssl::context::password_purpose) { return std::string(); });
  // OpenSSL's own messages stay out: they name no file and read like noise.
  boost::system::error_code ec;
  context->use_certificate_chain_file(tls.cert_file.string(), ec);
  if (ec) {
    throw InvalidInput(tls.cert_file.string() + ": not a PEM certificate (/tls/cert_file)",
                       "/tls/cert_file");
  }
  context->use_private_key_file(tls.key_file.string(), ssl::context::pem, ec);
  const bool mismatch =
      ec && ec.category() == boost::asio::error::get_ssl_category() &&
      ERR_GET_REASON(static_cast<unsigned long>(ec.value())) == X509_R_KEY_VALUES_MISMATCH;
  if (ec && !mismatch) {
    throw InvalidInput(
        tls.key_file.string() + ": not an unencrypted PEM private key (/tls/key_file)",
        "/tls/key_file");
  }
  if (mismatch || SSL_CTX_check_private_key(context->native_handle()) != 1) {
    throw InvalidInput(tls.key_file.string() + ": the key does not match the certificate " +
                           tls.cert_file.string() + " (/tls/key_file)",
                       "/tls/key_file");
  }
  return context;
}

}  // namespace pickcell::server
