// libgw_curl.so: libcurl's functions behind the table of curl_module.h. The names are taken
// without a call, so curl.h's type-checking macros do not apply; http_client.cpp passes the types
// each option documents.
#include "models/curl_module.h"

namespace {

const gw::models::CurlModule kModule = {
    gw::models::kCurlModuleVersion, curl_global_init, curl_easy_init,    curl_easy_cleanup,
    curl_slist_append,              curl_slist_free_all, curl_easy_setopt, curl_easy_perform,
    curl_easy_getinfo,              curl_easy_strerror, curl_easy_header, curl_getdate,
};

}  // namespace

extern "C" __attribute__((visibility("default"))) const void* gw_curl_module() { return &kModule; }
