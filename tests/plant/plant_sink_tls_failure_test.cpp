// The one reading of a TLS library's failure text that the cell's publisher
// (libmosquitto) and the plant sink (paho) share, on texts as OpenSSL 3 and
// libmosquitto 2.0 give them.

#include <gtest/gtest.h>

#include "pickcell/server/plant/tls_failure.hpp"

namespace pickcell::server {
namespace {

TEST(TlsFailure, OpenSslTextsAreReadAsWhatTheOperatorCanFix) {
  EXPECT_EQ(classify_tls_failure("error:0A000086:SSL routines::certificate verify failed"),
            TlsFailure::kUntrusted);
  EXPECT_EQ(classify_tls_failure("OpenSSL Error[0]: error:0A000086:SSL routines::certificate "
                                 "verify failed; unable to get local issuer certificate"),
            TlsFailure::kUntrusted);
  EXPECT_EQ(classify_tls_failure("Error: host name verification failed."), TlsFailure::kUntrusted);
  EXPECT_EQ(classify_tls_failure("error:0A00010B:SSL routines::wrong version number"),
            TlsFailure::kNotTls);
  EXPECT_EQ(classify_tls_failure("error:0A0000C6:SSL routines::packet length too long"),
            TlsFailure::kNotTls);
  EXPECT_EQ(classify_tls_failure("error:0A000126:SSL routines::unexpected eof while reading"),
            TlsFailure::kOther);
  EXPECT_EQ(classify_tls_failure(""), TlsFailure::kOther);
}

}  // namespace
}  // namespace pickcell::server
