// HTTPS and WSS with the config's `tls` section, on a self-signed certificate
// made in the test (OpenSSL's C API, so that nothing beyond libssl is
// needed), and the refusal of bad certificates and keys at start.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/socket.h>

#include <boost/asio/ssl.hpp>
#include <boost/beast/ssl.hpp>
#include <cstdio>
#include <fstream>
#include <memory>

#include "cli_run.hpp"
#include "pickcell/core/errors.hpp"
#include "server_fixture.hpp"

namespace pickcell {
namespace {

namespace ssl = boost::asio::ssl;
using json = nlohmann::json;
using test::http::verb;
using ::testing::HasSubstr;

struct FileCloser {
  void operator()(FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<FILE, FileCloser>;

/// A fresh P-256 key; `key_file`, if given, gets it as unencrypted PEM.
std::unique_ptr<EVP_PKEY, decltype(&EVP_PKEY_free)> new_key(const std::filesystem::path& key_file) {
  std::unique_ptr<EVP_PKEY, decltype(&EVP_PKEY_free)> key(EVP_EC_gen("P-256"), &EVP_PKEY_free);
  if (!key) throw std::runtime_error("EVP_EC_gen failed");
  File out(std::fopen(key_file.c_str(), "w"));
  if (!out || !PEM_write_PrivateKey(out.get(), key.get(), nullptr, nullptr, 0, nullptr, nullptr))
    throw std::runtime_error("cannot write " + key_file.string());
  return key;
}

/// A self-signed certificate for IP 127.0.0.1, valid for an hour, and its key.
void write_self_signed(const std::filesystem::path& cert_file,
                       const std::filesystem::path& key_file) {
  const auto key = new_key(key_file);
  std::unique_ptr<X509, decltype(&X509_free)> cert(X509_new(), &X509_free);
  X509_set_version(cert.get(), 2);
  ASN1_INTEGER_set(X509_get_serialNumber(cert.get()), 1);
  X509_gmtime_adj(X509_getm_notBefore(cert.get()), -60);
  X509_gmtime_adj(X509_getm_notAfter(cert.get()), 3600);
  X509_set_pubkey(cert.get(), key.get());
  X509_NAME* name = X509_get_subject_name(cert.get());
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>("127.0.0.1"), -1, -1, 0);
  X509_set_issuer_name(cert.get(), name);
  X509V3_CTX context;
  X509V3_set_ctx_nodb(&context);
  X509V3_set_ctx(&context, cert.get(), cert.get(), nullptr, nullptr, 0);
  for (auto [nid, value] : {std::pair{NID_subject_alt_name, "IP:127.0.0.1"},
                            {NID_basic_constraints, "critical,CA:TRUE"}}) {
    X509_EXTENSION* extension = X509V3_EXT_conf_nid(nullptr, &context, nid, value);
    X509_add_ext(cert.get(), extension, -1);
    X509_EXTENSION_free(extension);
  }
  if (!X509_sign(cert.get(), key.get(), EVP_sha256())) throw std::runtime_error("X509_sign");
  File out(std::fopen(cert_file.c_str(), "w"));
  if (!out || !PEM_write_X509(out.get(), cert.get()))
    throw std::runtime_error("cannot write " + cert_file.string());
}

class Tls : public test::ServerTest {
 protected:
  void adjust(server::ServerConfig& config) const override {
    write_self_signed(file("cert.pem"), file("key.pem"));
    config.tls = server::TlsConfig{file("cert.pem"), file("key.pem")};
  }

  /// A client that trusts only the test's certificate and checks its address.
  std::unique_ptr<ssl::context> client_context() const {
    auto context = std::make_unique<ssl::context>(ssl::context::tls_client);
    context->load_verify_file(file("cert.pem").string());
    context->set_verify_mode(ssl::verify_peer);
    return context;
  }
  template <class SslStream>
  void connect(SslStream& stream) {
    auto& tcp = test::beast::get_lowest_layer(stream);
    tcp.connect(test::tcp::endpoint(test::net::ip::make_address("127.0.0.1"), port()));
    const timeval timeout{10, 0};  // a hang fails the test instead of blocking it
    setsockopt(tcp.socket().native_handle(), SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    X509_VERIFY_PARAM_set1_ip_asc(SSL_get0_param(stream.native_handle()), "127.0.0.1");
    stream.handshake(ssl::stream_base::client);
  }
  test::HttpResponse https(const test::HttpRequest& request) {
    test::net::io_context io;
    auto context = client_context();
    test::beast::ssl_stream<test::beast::tcp_stream> stream(io, *context);
    connect(stream);
    test::http::write(stream, request);
    test::beast::flat_buffer buffer;
    test::HttpResponse response;
    test::http::read(stream, buffer, response);
    return response;
  }
};

TEST_F(Tls, ServesHttpsWithTheSecurityHeaders) {
  const auto health = https(test::make_request(verb::get, "/api/v1/health"));
  EXPECT_EQ(health.result_int(), 200);
  EXPECT_EQ(health["X-Frame-Options"], "DENY");
  const auto page = https(test::make_request(verb::get, "/"));
  EXPECT_EQ(page.result_int(), 200);
  EXPECT_THAT(page.body(), HasSubstr("<title>pickcell</title>"));
}

TEST_F(Tls, TheSessionCookieIsSecure) {
  const auto login = https(
      test::make_request(verb::post, "/api/v1/login",
                         json{{"username", "admin"}, {"password", test::kAdminPassword}}.dump()));
  ASSERT_EQ(login.result_int(), 200) << login.body();
  const std::string cookie(login[test::http::field::set_cookie]);
  EXPECT_THAT(cookie, HasSubstr("; Secure"));
  EXPECT_THAT(cookie, HasSubstr("HttpOnly"));
}

TEST_F(Tls, StreamsOverWss) {
  test::net::io_context io;
  auto context = client_context();
  test::beast::websocket::stream<test::beast::ssl_stream<test::beast::tcp_stream>> ws(io, *context);
  connect(ws.next_layer());
  ws.handshake("127.0.0.1:" + std::to_string(port()), "/api/v1/stream?token=" + admin_token_);
  auto next = [&ws] {
    test::beast::flat_buffer buffer;
    ws.read(buffer);
    return json::parse(test::beast::buffers_to_string(buffer.data()));
  };
  EXPECT_EQ(next()["topic"], "hello");
  ws.write(test::net::buffer(json{{"subscribe", {"state"}}}.dump()));
  const json subscribed = next();
  EXPECT_EQ(subscribed["topic"], "subscribed");
  EXPECT_EQ(subscribed["topics"], json({"state"}));
  ws.close(test::beast::websocket::close_code::normal);
}

TEST_F(Tls, PlainHttpOnTheTlsPortGetsNoAnswer) {
  test::HttpClient plain(port());
  EXPECT_THROW(plain.send(verb::get, "/api/v1/health"), std::exception);
}

/// Bad certificates and keys: refused at start, naming the file and field.
class TlsRefusal : public test::TempDirTest {
 protected:
  server::ServerConfig config_with(const std::filesystem::path& cert,
                                   const std::filesystem::path& key) const {
    server::ServerConfig config;
    config.port = 0;
    config.db = file("server.db");
    config.fast_password_hashing = true;
    config.tls = server::TlsConfig{cert, key};
    return config;
  }
  /// The InvalidInput's field, or "" if it threw something else or nothing.
  std::string refused_field(const server::ServerConfig& config, const std::string& words) const {
    try {
      server::PickcellServer server(config);
    } catch (const InvalidInput& e) {
      EXPECT_THAT(e.what(), HasSubstr(words));
      return e.field();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "threw " << e.what();
    }
    return "";
  }
};

TEST_F(TlsRefusal, AMissingFileIsAnIoError) {
  write_self_signed(file("cert.pem"), file("key.pem"));
  EXPECT_THROW(server::PickcellServer(config_with(file("nope.pem"), file("key.pem"))), IoError);
  EXPECT_THROW(server::PickcellServer(config_with(file("cert.pem"), file("nope.pem"))), IoError);
  EXPECT_FALSE(std::filesystem::exists(file("server.db")));  // refused before anything opened
}

TEST_F(TlsRefusal, NotPemOrAnotherKeyIsInvalidInput) {
  write_self_signed(file("cert.pem"), file("key.pem"));
  new_key(file("other-key.pem"));
  std::ofstream(file("junk.pem")) << "-----BEGIN CERTIFICATE-----\nnot base64\n";
  EXPECT_EQ(refused_field(config_with(file("junk.pem"), file("key.pem")), "not a PEM certificate"),
            "/tls/cert_file");
  EXPECT_EQ(refused_field(config_with(file("cert.pem"), file("junk.pem")), "private key"),
            "/tls/key_file");
  EXPECT_EQ(refused_field(config_with(file("cert.pem"), file("other-key.pem")),
                          "does not match the certificate"),
            "/tls/key_file");
}

TEST_F(TlsRefusal, TheConfigSectionIsChecked) {
  server::ServerConfig config;
  auto field_of = [&config](const json& j) {
    try {
      server::apply_config_json(j, config);
    } catch (const InvalidInput& e) {
      return e.field();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(field_of({{"tls", {{"cert_file", "c.pem"}, {"key_file", "k.pem"}, {"pass", "x"}}}}),
            "/tls/pass");
  EXPECT_EQ(field_of({{"tls", {{"cert_file", "c.pem"}}}}), "/tls/key_file");
  EXPECT_EQ(field_of({{"tls", {{"cert_file", 3}, {"key_file", "k.pem"}}}}), "/tls/cert_file");
  EXPECT_EQ(field_of({{"tls", "on"}}), "/tls");
  EXPECT_EQ(field_of({{"limits", {{"first_byte_timeout_s", 0}}}}), "/limits/first_byte_timeout_s");
  EXPECT_EQ(field_of({{"limits", {{"max_connections_per_address", 0}}}}),
            "/limits/max_connections_per_address");
  EXPECT_EQ(field_of({{"tls", {{"cert_file", "c.pem"}, {"key_file", "k.pem"}}},
                      {"limits",
                       {{"first_byte_timeout_s", 1.5},
                        {"keep_alive_timeout_s", 3},
                        {"max_connections_per_address", 16}}}}),
            "accepted");
  ASSERT_TRUE(config.tls);
  EXPECT_EQ(config.tls->key_file, "k.pem");
  EXPECT_EQ(config.limits.first_byte_timeout_s, 1.5);
  EXPECT_EQ(config.limits.keep_alive_timeout_s, 3.0);
  EXPECT_EQ(config.limits.max_connections_per_address, 16u);
}

TEST_F(TlsRefusal, ServeExitsWithTwoOnABadCertificate) {
  new_key(file("key.pem"));
  std::ofstream(file("serve.json")) << json{{"tls",
                                             {{"cert_file", file("missing.pem").string()},
                                              {"key_file", file("key.pem").string()}}}}
                                           .dump();
  const auto run = test::run_cli("serve --port 0 --config " + file("serve.json").string() +
                                 " --db " + file("serve.db").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("missing.pem: cannot read the TLS certificate"));
}

}  // namespace
}  // namespace pickcell
