// The HTTP module, libgw_curl.so (curl_module.cpp), loaded by the first request to a model server
// (http_client.cpp, core/modules.h): libcurl brings GnuTLS, Kerberos, LDAP, libssh2, RTMP, nghttp2
// and more with it, which a command that talks to no server (verify, perceive, an offline plan)
// should not load. The table holds libcurl's own functions, called as the library documents them.
#pragma once

#include <curl/curl.h>

#include <ctime>

namespace gw::models {

struct CurlModule {
  int version;
  CURLcode (*global_init)(long flags);
  CURL* (*easy_init)();
  void (*easy_cleanup)(CURL* handle);
  curl_slist* (*slist_append)(curl_slist* list, const char* text);
  void (*slist_free_all)(curl_slist* list);
  CURLcode (*easy_setopt)(CURL* handle, CURLoption option, ...);
  CURLcode (*easy_perform)(CURL* handle);
  CURLcode (*easy_getinfo)(CURL* handle, CURLINFO info, ...);
  const char* (*easy_strerror)(CURLcode code);
  CURLHcode (*easy_header)(CURL* handle, const char* name, size_t index, unsigned int origin, int request,
                           curl_header** out);
  time_t (*getdate)(const char* text, const time_t* unused);
};
constexpr int kCurlModuleVersion = 1;

}  // namespace gw::models
