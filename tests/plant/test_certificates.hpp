#pragma once
// Test helper: a CA and a server certificate for 127.0.0.1 and localhost
// signed by it, made by the `openssl` CLI in a folder of the test's (PEM,
// EC P-256, valid for a day). A second call with another folder makes an
// unrelated CA: the "wrong CA" of the TLS tests.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "mosquitto_broker.hpp"

namespace pickcell::test {

/// ca.pem, server.pem, server.key in `dir` (created); throws with openssl's
/// output when it fails.
inline BrokerTls make_test_certificates(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  const std::string d = dir.string();
  std::ofstream(dir / "san.cnf") << "subjectAltName = IP:127.0.0.1, DNS:localhost\n"
                                 << "basicConstraints = CA:FALSE\n"
                                 << "keyUsage = digitalSignature, keyEncipherment\n"
                                 << "extendedKeyUsage = serverAuth\n";
  const std::string log = d + "/openssl.log";
  const std::string commands =
      "cd '" + d + "' && " +
      "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -days 1 "
      "-subj '/CN=pickcell test CA' -keyout ca.key -out ca.pem && "
      "openssl req -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes "
      "-subj '/CN=localhost' -keyout server.key -out server.csr && "
      "openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key -CAcreateserial -days 1 "
      "-extfile san.cnf -out server.pem && chmod 644 server.key";
  if (std::system((commands + " >'" + log + "' 2>&1").c_str()) != 0)
    throw std::runtime_error("openssl failed: " + read_text(log));
  return {dir / "ca.pem", dir / "server.pem", dir / "server.key"};
}

}  // namespace pickcell::test
