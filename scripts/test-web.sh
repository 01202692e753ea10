#!/usr/bin/env bash
# Browser tests: the wasm-bindgen tests of the binding in headless Chromium,
# then the end-to-end tests of the page (tests/web, Playwright driving the
# system Chromium), which also write docs/screenshots/results.png and the
# tablet screenshots docs/screenshots/tablet-*.png (docs/accessibility.md).
cd "$(dirname "$0")/.."
. scripts/lib-web.sh

ensure_chromium
scripts/build-web.sh

say "wasm-bindgen tests in headless Chromium"
CHROMEDRIVER=/usr/bin/chromedriver \
  cargo test --target wasm32-unknown-unknown --no-default-features --test wasm_binding

say "end-to-end tests of the page"
cargo build --release --bin shankgait   # the e2e tests compare the page with the CLI
(cd tests/web && npm ci --no-audit --no-fund --silent && npm test)
