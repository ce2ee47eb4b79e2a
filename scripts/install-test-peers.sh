#!/usr/bin/env bash
# Installs the npm peers the model-client tests talk to into build-peers/ (ignored by git):
# @dwmkerr/mock-llm, an independent OpenAI-compatible mock server, and js-yaml, with which the
# tests extract the chat-completions request schema from ../shared/spec/openai-openapi.yaml.
# Safe to run more than once: npm keeps what is already installed at the pinned versions.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PEERS="${ROOT}/build-peers"
MOCK_LLM_VERSION="0.1.29"
JS_YAML_VERSION="4.1.0"

if ! command -v npm >/dev/null 2>&1; then
  echo "install-test-peers: npm not found (Debian: apt-get install -y nodejs npm)" >&2
  exit 1
fi

mkdir -p "${PEERS}"
if [ ! -f "${PEERS}/package.json" ]; then
  printf '{\n  "name": "groundwork-test-peers",\n  "private": true\n}\n' >"${PEERS}/package.json"
fi

wanted() {  # true when package $1 is installed at version $2
  local manifest="${PEERS}/node_modules/$1/package.json"
  [ -f "${manifest}" ] && node -e 'process.exit(require(process.argv[1]).version === process.argv[2] ? 0 : 1)' "${manifest}" "$2"
}

if wanted "@dwmkerr/mock-llm" "${MOCK_LLM_VERSION}" && wanted "js-yaml" "${JS_YAML_VERSION}"; then
  echo "install-test-peers: peers already installed in ${PEERS}"
  exit 0
fi

echo "install-test-peers: installing @dwmkerr/mock-llm@${MOCK_LLM_VERSION} js-yaml@${JS_YAML_VERSION}"
npm install --prefix "${PEERS}" --no-audit --no-fund --loglevel=error \
  "@dwmkerr/mock-llm@${MOCK_LLM_VERSION}" "js-yaml@${JS_YAML_VERSION}"
echo "install-test-peers: done (${PEERS})"
