// HTTP transport to model servers (libcurl): connect and total timeouts, cancellation from another
// thread, retries with exponential backoff and jitter on connection errors, 429 and 5xx (honouring
// Retry-After), a cap on the reply size, TLS verification, proxies from the environment.
#pragma once

#include "core/result.h"
#include "models/backend.h"

#include <functional>
#include <string>
#include <vector>

namespace gw::models {

struct HttpOptions {
  double connectTimeoutS = 10;
  double totalTimeoutS = 300;   // per attempt; a timeout is not retried (it bounds the user's wait)
  int maxAttempts = 4;          // 1 = no retries
  double backoffBaseS = 0.5;    // first retry after 0.25..0.5 s, doubling each time
  double backoffMaxS = 16;
  double retryAfterMaxS = 120;  // a server asking for a longer pause fails the call instead
  std::size_t maxResponseBytes = 32u << 20;
  unsigned jitterSeed = 0;      // 0: seeded from std::random_device
  // Waits between attempts; returns false when cancelled. Tests inject one that records.
  std::function<bool(double seconds, const CancelFlag* cancel)> sleep;
};

struct HttpRequest {
  std::string url;
  std::string body;                  // sent as application/json
  std::vector<std::string> headers;  // "Name: value"
  std::string secret;                // an API key: removed from every message and body excerpt
  // Receives the body of a 2xx reply as it arrives (streaming); returning false aborts the
  // transfer ("aborted: ..."), after which the caller reports its own reason.
  std::function<bool(const char* data, std::size_t size)> onData;
  std::function<void()> onRetry;     // called before a retry: discard what onData got so far
};

struct HttpResponse {
  long status = 0;
  std::string body;         // the whole body (also for streamed replies), at most maxResponseBytes
  std::string contentType;
  int attempts = 0;
  double elapsedMs = 0;     // all attempts and waits together
  std::vector<double> waitsS;  // the pauses taken before each retry
  double retryAfterS = -1;  // the last Retry-After the server sent, -1 when none
};

// Sends a POST. Fails only when no HTTP reply came back: "network error: ...", "timed out: ...",
// "cancelled: ...", "reply too large: ...". A final HTTP error status (after retries for 429/5xx)
// is returned as a response; describeHttpError() makes its message.
Result<HttpResponse> httpPost(const HttpRequest& request, const HttpOptions& options,
                              const CancelFlag* cancel = nullptr);

// "HTTP 401 from http://host/v1/chat/completions: Incorrect API key provided" (the server's own
// error message when its body carries one, else a short excerpt of the body), key removed.
std::string describeHttpError(const HttpResponse& response, const std::string& url,
                              const std::string& secret);

// Removes every occurrence of `secret` (when at least 4 characters long) from `text`.
std::string redactSecret(std::string text, const std::string& secret);

// Seconds to wait from a Retry-After value (delta-seconds or an HTTP date); negative when absent
// or unreadable.
double parseRetryAfter(const std::string& value, double nowEpochS);

// Joins a base URL and a path without doubling or dropping the slash.
std::string joinUrl(const std::string& base, const std::string& path);

}  // namespace gw::models
