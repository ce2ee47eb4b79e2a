// What the HTTP transport takes from a model server's reply besides the body it hands on: the
// Retry-After header's value (delta-seconds or an HTTP date, through parseRetryAfter, which
// httpPost calls on the header curl found) and the body of an error status (describeHttpError,
// with the API key redacted). The input's first line is the header value, the rest the body;
// the first byte picks the status.
#include "fuzz_support.h"
#include "models/http_client.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gw::fuzz::Bytes in(data, size);
  const long statuses[] = {429, 500, 503, 401, 404, 400, 302, 200};
  gw::models::HttpResponse response;
  response.status = statuses[in.byte() % 8];
  const std::string rest = in.rest();
  const auto eol = rest.find('\n');
  const std::string value = rest.substr(0, eol);
  response.body = eol == std::string::npos ? std::string() : rest.substr(eol + 1);
  const double wait = gw::models::parseRetryAfter(value, 1.7e9);
  if (wait != wait) __builtin_trap();  // never NaN: the transport compares it with its limit
  const std::string key = "sk-fuzz-secret";
  const std::string message = gw::models::describeHttpError(response, "http://127.0.0.1:8080/v1", key);
  if (message.find(key) != std::string::npos) __builtin_trap();
  (void)gw::models::joinUrl(value, response.body);
  return 0;
}
