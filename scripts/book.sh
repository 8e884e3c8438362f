#!/usr/bin/env bash
# The documentation site: mdBook builds docs/ (docs/SUMMARY.md is the table of
# contents, book.toml the settings) into target/book, then
# scripts/book_links.py checks every link of the built site. mdBook comes from
# crates.io (cargo install, about 3 minutes on two cores the first time;
# later runs find it in ~/.cargo/bin).
set -euo pipefail
cd "$(dirname "$0")/.."
version=0.5.4
if ! mdbook --version 2>/dev/null | grep -qF "$version"; then
  echo "installing mdbook $version from crates.io"
  cargo install --locked --quiet mdbook --version "$version" --no-default-features
fi
mdbook build
${PYTHON:-python3} scripts/book_links.py target/book
