#!/usr/bin/env bash
# Installs the npm peers the model-client tests talk to into build-peers/ (ignored by git):
# @dwmkerr/mock-llm, an independent OpenAI-compatible mock server, and js-yaml, with which the
# tests extract the chat-completions request schema from ../shared/spec/openai-openapi.yaml;
# and the reference TypeScript MCAP writer (@mcap/core, with @foxglove/rosmsg and
# @foxglove/rosmsg2-serialization for CDR, @foxglove/wasm-zstd and lz4js for
# compressed chunks) with which the recordings tests write their MCAP files; and the reference
# Foxglove WebSocket server (@foxglove/ws-protocol over ws) that the live Foxglove source is
# tested against, publishing CDR (rosmsg2-serialization) and ROS 1 (@foxglove/rosmsg-serialization)
# messages.
# Safe to run more than once: npm keeps what is already installed at the pinned versions.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PEERS="${ROOT}/build-peers"
MOCK_LLM_VERSION="0.1.29"
JS_YAML_VERSION="4.1.0"
MCAP_PEERS=("@mcap/core@2.2.2" "@foxglove/rosmsg@5.0.5" "@foxglove/rosmsg2-serialization@3.1.0"
            "@foxglove/wasm-zstd@1.0.1" "lz4js@0.2.0")
FOXGLOVE_PEERS=("@foxglove/ws-protocol@0.8.0" "ws@8.18.0" "@foxglove/rosmsg-serialization@2.0.4")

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

all_wanted() {
  wanted "@dwmkerr/mock-llm" "${MOCK_LLM_VERSION}" && wanted "js-yaml" "${JS_YAML_VERSION}" || return 1
  local spec
  for spec in "${MCAP_PEERS[@]}" "${FOXGLOVE_PEERS[@]}"; do wanted "${spec%@*}" "${spec##*@}" || return 1; done
}

if all_wanted; then
  echo "install-test-peers: peers already installed in ${PEERS}"
  exit 0
fi

echo "install-test-peers: installing @dwmkerr/mock-llm@${MOCK_LLM_VERSION} js-yaml@${JS_YAML_VERSION} ${MCAP_PEERS[*]} ${FOXGLOVE_PEERS[*]}"
npm install --prefix "${PEERS}" --no-audit --no-fund --loglevel=error \
  "@dwmkerr/mock-llm@${MOCK_LLM_VERSION}" "js-yaml@${JS_YAML_VERSION}" "${MCAP_PEERS[@]}" "${FOXGLOVE_PEERS[@]}"
echo "install-test-peers: done (${PEERS})"
