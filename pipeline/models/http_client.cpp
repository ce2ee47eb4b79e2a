#include "models/http_client.h"
#include "core/numbers.h"

#include "core/json_limits.h"
#include "core/modules.h"
#include "models/answer.h"
#include "models/curl_module.h"
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

namespace gw::models {

namespace {

using Clock = std::chrono::steady_clock;

// A timeout longer than a day (1e7, inf) is taken as a day: the milliseconds curl gets must fit a
// long, and nobody waits longer for one reply.
constexpr double kMaxTimeoutS = 86400;

double clampedTimeoutS(double s) { return std::min(s, kMaxTimeoutS); }

long timeoutMs(double s) { return static_cast<long>(std::ceil(clampedTimeoutS(s) * 1000)); }

// libcurl, loaded with the first request (curl_module.h); nullptr and `error` when it cannot be.
const CurlModule* curlModule(std::string* error = nullptr) {
  static std::string loadError;
  static const CurlModule* module = [] {
    auto* m = static_cast<const CurlModule*>(
        modules::load("libgw_curl.so", GW_CURL_MODULE, "gw_curl_module", kCurlModuleVersion, loadError));
    if (m) m->global_init(CURL_GLOBAL_DEFAULT);
    return m;
  }();
  if (error) *error = loadError;
  return module;
}
const CurlModule& curl() { return *curlModule(); }  // only once httpPost has it loaded

bool defaultSleep(double seconds, const CancelFlag* cancel) {
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  while (Clock::now() < until) {
    if (cancel && cancel->load()) return false;
    const Clock::duration left = until - Clock::now();
    std::this_thread::sleep_for(std::min<Clock::duration>(left, std::chrono::milliseconds(20)));
  }
  return !(cancel && cancel->load());
}

struct Transfer {
  CURL* handle = nullptr;
  const HttpRequest* request = nullptr;
  const CancelFlag* cancel = nullptr;
  std::size_t maxBytes = 0;
  std::string body;
  bool tooLarge = false;
  bool readerStopped = false;
};

std::size_t onBody(char* data, std::size_t size, std::size_t count, void* user) {
  auto* t = static_cast<Transfer*>(user);
  const std::size_t n = size * count;
  if (t->body.size() + n > t->maxBytes) {
    t->tooLarge = true;
    return 0;
  }
  t->body.append(data, n);
  long status = 0;
  curl().easy_getinfo(t->handle, CURLINFO_RESPONSE_CODE, &status);
  if (t->request->onData && status >= 200 && status < 300 && !t->request->onData(data, n)) {
    t->readerStopped = true;
    return 0;
  }
  return n;
}

int onProgress(void* user, curl_off_t, curl_off_t, curl_off_t, curl_off_t) {
  auto* t = static_cast<Transfer*>(user);
  return t->cancel && t->cancel->load() ? 1 : 0;
}

struct CurlDeleter {
  void operator()(CURL* h) const { curl().easy_cleanup(h); }
};
struct SlistDeleter {
  void operator()(curl_slist* l) const { curl().slist_free_all(l); }
};

std::string hostOf(const std::string& url) {
  auto start = url.find("://");
  start = start == std::string::npos ? 0 : start + 3;
  const auto end = url.find('/', start);
  return url.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

// What went wrong, in the user's words, and whether trying again may help.
struct Failure {
  std::string message;
  bool retryable = false;
};

Failure classify(CURLcode code, const Transfer& t, const std::string& url, const HttpOptions& o,
                 const char* detail) {
  const std::string host = hostOf(url);
  const std::string why = detail && *detail ? std::string(" (") + detail + ")" : std::string();
  switch (code) {
    case CURLE_ABORTED_BY_CALLBACK:
      return {"cancelled: the request to " + url + " was cancelled", false};
    case CURLE_WRITE_ERROR:
    case CURLE_FILESIZE_EXCEEDED:
      if (t.readerStopped) return {"aborted: the reply from " + url + " was refused by its reader", false};
      return {"reply too large: " + url + " sent more than " + std::to_string(o.maxResponseBytes) + " bytes",
              false};
    case CURLE_OPERATION_TIMEDOUT:
      return {"timed out: " + url + " gave no complete reply within the time limit (" +
                  formatGeneral(clampedTimeoutS(o.totalTimeoutS)) + " s total, " +
                  formatGeneral(clampedTimeoutS(o.connectTimeoutS)) + " s to connect)" + why,
              false};
    case CURLE_COULDNT_CONNECT:
      return {"network error: cannot connect to " + host + " (is the model server running?)" + why, true};
    case CURLE_COULDNT_RESOLVE_HOST:
    case CURLE_COULDNT_RESOLVE_PROXY:
      return {"network error: cannot resolve the host name in " + url + why, false};
    case CURLE_RECV_ERROR:
    case CURLE_SEND_ERROR:
      return {"network error: the connection to " + host + " broke (reset by the server?)" + why, true};
    case CURLE_GOT_NOTHING:
      return {"network error: " + host + " closed the connection without replying", true};
    case CURLE_PARTIAL_FILE:
      return {"network error: the reply from " + host + " ended before it was complete" + why, true};
    case CURLE_URL_MALFORMAT:
    case CURLE_UNSUPPORTED_PROTOCOL:
      return {"bad URL: '" + url + "' is not an http:// or https:// address" + why, false};
    case CURLE_PEER_FAILED_VERIFICATION:
    case CURLE_SSL_CACERT_BADFILE:
    case CURLE_SSL_CONNECT_ERROR:
      return {"network error: TLS with " + host + " failed; its certificate could not be verified" + why,
              false};
    default:
      return {"network error: " + url + ": " + curl().easy_strerror(code) + why, true};
  }
}

// Proxies come from the environment (http_proxy, https_proxy, no_proxy), but a model server on
// this machine is never reached through one.
std::string loopbackNoProxy() {
  std::string list;
  for (const char* name : {"NO_PROXY", "no_proxy"}) {
    const char* value = std::getenv(name);
    if (value && *value) {
      list = value;
      break;
    }
  }
  if (list == "*") return list;
  return list + (list.empty() ? "" : ",") + "localhost,127.0.0.1,::1";
}

bool retryableStatus(long status) {
  return status == 429 || (status >= 500 && status <= 599 && status != 501 && status != 505);
}

struct Attempt {
  CURLcode code = CURLE_OK;
  long status = 0;
  std::string contentType;
  std::string retryAfter;
  std::string detail;
};

Attempt performOnce(const HttpRequest& request, const HttpOptions& o, Transfer& t) {
  Attempt a;
  std::unique_ptr<CURL, CurlDeleter> handle(curl().easy_init());
  if (!handle) {
    a.code = CURLE_FAILED_INIT;
    return a;
  }
  CURL* h = handle.get();
  t.handle = h;
  curl_slist* raw = curl().slist_append(nullptr, "Content-Type: application/json");
  raw = curl().slist_append(raw, "Expect:");  // no 100-continue round trip for large images
  for (const auto& header : request.headers) raw = curl().slist_append(raw, header.c_str());
  std::unique_ptr<curl_slist, SlistDeleter> headers(raw);
  char errors[CURL_ERROR_SIZE] = {0};
  curl().easy_setopt(h, CURLOPT_URL, request.url.c_str());
  curl().easy_setopt(h, CURLOPT_PROTOCOLS_STR, "http,https");
  curl().easy_setopt(h, CURLOPT_POST, 1L);
  curl().easy_setopt(h, CURLOPT_POSTFIELDS, request.body.data());
  curl().easy_setopt(h, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(request.body.size()));
  curl().easy_setopt(h, CURLOPT_HTTPHEADER, headers.get());
  curl().easy_setopt(h, CURLOPT_USERAGENT, "groundwork/0.1");
  curl().easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
  curl().easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS, timeoutMs(o.connectTimeoutS));
  curl().easy_setopt(h, CURLOPT_TIMEOUT_MS, timeoutMs(o.totalTimeoutS));
  curl().easy_setopt(h, CURLOPT_SSL_VERIFYPEER, 1L);
  curl().easy_setopt(h, CURLOPT_SSL_VERIFYHOST, 2L);
  curl().easy_setopt(h, CURLOPT_FOLLOWLOCATION, 0L);  // a redirect must not carry the key elsewhere
  curl().easy_setopt(h, CURLOPT_ACCEPT_ENCODING, "");
  const std::string noProxy = loopbackNoProxy();
  curl().easy_setopt(h, CURLOPT_NOPROXY, noProxy.c_str());
  curl().easy_setopt(h, CURLOPT_MAXFILESIZE_LARGE, static_cast<curl_off_t>(o.maxResponseBytes));
  curl().easy_setopt(h, CURLOPT_WRITEFUNCTION, onBody);
  curl().easy_setopt(h, CURLOPT_WRITEDATA, &t);
  curl().easy_setopt(h, CURLOPT_NOPROGRESS, 0L);
  curl().easy_setopt(h, CURLOPT_XFERINFOFUNCTION, onProgress);
  curl().easy_setopt(h, CURLOPT_XFERINFODATA, &t);
  curl().easy_setopt(h, CURLOPT_ERRORBUFFER, errors);
  a.code = curl().easy_perform(h);
  a.detail = errors;
  curl().easy_getinfo(h, CURLINFO_RESPONSE_CODE, &a.status);
  char* type = nullptr;
  if (curl().easy_getinfo(h, CURLINFO_CONTENT_TYPE, &type) == CURLE_OK && type) a.contentType = type;
  curl_header* retry = nullptr;
  if (curl().easy_header(h, "Retry-After", 0, CURLH_HEADER, -1, &retry) == CURLHE_OK && retry && retry->value)
    a.retryAfter = retry->value;
  return a;
}

double backoffSeconds(const HttpOptions& o, int retry, std::mt19937& rng) {
  const double full = std::min(o.backoffMaxS, o.backoffBaseS * std::pow(2.0, retry - 1));
  std::uniform_real_distribution<double> jitter(0.5, 1.0);
  return full * jitter(rng);
}

}  // namespace

std::string redactSecret(std::string text, const std::string& secret) {
  if (secret.size() < 4) return text;
  for (auto pos = text.find(secret); pos != std::string::npos; pos = text.find(secret, pos))
    text.replace(pos, secret.size(), "[redacted]");
  return text;
}

double parseRetryAfter(const std::string& value, double nowEpochS) {
  const auto first = value.find_first_not_of(" \t");
  if (first == std::string::npos) return -1;
  const std::string v = value.substr(first, value.find_last_not_of(" \t\r\n") - first + 1);
  if (std::all_of(v.begin(), v.end(), [](unsigned char c) { return std::isdigit(c); }))
    return v.size() > 9 ? 1e9 : static_cast<double>(parseInteger(v).value_or(-1));
  const CurlModule* c = curlModule();  // an HTTP date is read by libcurl's own parser
  if (!c) return -1;
  const time_t when = c->getdate(v.c_str(), nullptr);
  if (when < 0) return -1;
  return std::max(0.0, static_cast<double>(when) - nowEpochS);
}

std::string joinUrl(const std::string& base, const std::string& path) {
  std::string b = base;
  while (!b.empty() && b.back() == '/') b.pop_back();
  return b + (path.empty() || path.front() == '/' ? path : "/" + path);
}

std::string describeHttpError(const HttpResponse& response, const std::string& url,
                              const std::string& secret) {
  std::string detail;
  const auto parsed = parseJsonBounded(response.body, "the error body");
  const nlohmann::json body = parsed ? *parsed : nlohmann::json();
  if (body.is_object()) {
    const auto& err = body.contains("error") ? body["error"] : body;
    if (err.is_string()) detail = err.get<std::string>();
    else if (err.is_object() && err.contains("message") && err["message"].is_string())
      detail = err["message"].get<std::string>();
    if (body.contains("message") && body["message"].is_string())
      detail += (detail.empty() ? "" : ": ") + body["message"].get<std::string>();
  }
  if (detail.empty()) detail = response.body.empty() ? "(empty body)" : response.body;
  detail = redactSecret(detail, secret);  // before the excerpt cuts a key in two
  std::string hint;
  if (response.status == 401 || response.status == 403) hint = " (check the API key)";
  else if (response.status == 404) hint = " (check the base URL and the model name)";
  else if (response.status == 413) hint = " (the request is too large for this server)";
  else if (response.status == 429) hint = " (rate limited)";
  if (response.retryAfterS > 0)
    hint += " (the server asks to wait " + std::to_string(static_cast<long long>(std::ceil(response.retryAfterS))) +
            " s before trying again)";
  std::string message = "HTTP " + std::to_string(response.status) + " from " + url + ": " +
                        excerpt(detail, 200) + hint;
  if (response.attempts > 1) message += " after " + std::to_string(response.attempts) + " attempts";
  return redactSecret(message, secret);
}

Result<HttpResponse> httpPost(const HttpRequest& request, const HttpOptions& options,
                              const CancelFlag* cancel) {
  for (const auto& [name, value] : {std::pair<const char*, double>{"total", options.totalTimeoutS},
                                    {"connect", options.connectTimeoutS}})
    if (!(value > 0))  // also NaN
      return makeError("bad timeout: the " + std::string(name) + " timeout must be a positive number of seconds, not " +
                       formatGeneral(value));
  std::string curlError;
  if (!curlModule(&curlError)) return makeError("network error: " + request.url + ": " + curlError);
  const auto started = Clock::now();
  std::mt19937 rng(options.jitterSeed ? options.jitterSeed : std::random_device{}());
  auto sleep = options.sleep ? options.sleep : defaultSleep;
  HttpResponse response;
  const int attempts = std::max(1, options.maxAttempts);
  for (int attempt = 1;; ++attempt) {
    if (cancel && cancel->load()) return makeError("cancelled: the request to " + request.url + " was cancelled");
    if (attempt > 1 && request.onRetry) request.onRetry();
    Transfer t;
    t.request = &request;
    t.cancel = cancel;
    t.maxBytes = options.maxResponseBytes;
    const Attempt a = performOnce(request, options, t);
    response.attempts = attempt;
    double wait = -1;
    if (a.code == CURLE_OK) {
      response.status = a.status;
      response.body = std::move(t.body);
      response.contentType = a.contentType;
      response.retryAfterS = a.retryAfter.empty() ? -1 : parseRetryAfter(a.retryAfter, std::time(nullptr));
      if (!retryableStatus(a.status) || attempt >= attempts) break;
      if (response.retryAfterS > options.retryAfterMaxS) break;
      wait = response.retryAfterS >= 0 ? response.retryAfterS : backoffSeconds(options, attempt, rng);
    } else {
      const Failure f = classify(a.code, t, request.url, options, a.detail.c_str());
      if (!f.retryable || attempt >= attempts) {
        const std::string tries = attempt > 1 ? " after " + std::to_string(attempt) + " attempts" : "";
        return makeError(redactSecret(f.message + tries, request.secret));
      }
      wait = backoffSeconds(options, attempt, rng);
    }
    response.waitsS.push_back(wait);
    if (!sleep(wait, cancel)) return makeError("cancelled: the request to " + request.url + " was cancelled");
  }
  response.elapsedMs = std::chrono::duration<double, std::milli>(Clock::now() - started).count();
  return response;
}

}  // namespace gw::models
