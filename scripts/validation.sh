#!/usr/bin/env bash
# Regenerates docs/validation.md (and the figures the examples draw into docs/img) from the
# code (the examples, two shipped campaigns and the notes files), so the page cannot drift from
# what the code computes.
#
#   scripts/validation.sh           rewrite docs/validation.md
#   scripts/validation.sh --check   regenerate into a temporary file and diff it against
#                                   docs/validation.md; exit 1 on any difference
#
# PROFILE=release (default) or PROFILE=test (reuses the build of `cargo test`; the numbers are
# the same, Rust does not reorder floating-point arithmetic across optimization levels), and
# ROTORFAULT_BIN=path to use an already built binary for the campaign runs (CI passes the one
# `cargo test` built).
set -euo pipefail
cd "$(dirname "$0")/.."
profile="${PROFILE:-release}"
check=0
[[ "${1:-}" == "--check" ]] && check=1

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
page="$work/validation.md"
run() { cargo run --quiet --locked --profile "$profile" "$@"; }
bin() {
  if [[ -n "${ROTORFAULT_BIN:-}" ]]; then "$ROTORFAULT_BIN" "$@"; else run -- "$@"; fi
}

run --example validation > "$page"
run --example seed000 >> "$page"
cat examples/seed000_notes.md >> "$page"
run --example seed001 >> "$page"
cat examples/seed001_notes.md >> "$page"
bin run campaigns/ganguli1995_hover.toml --out "$work/out" --progress none > /dev/null
printf '\n## 6. Feature map against seed 000 Table 6 (hover)\n\n' >> "$page"
bin featuremap "$work/out/ganguli1995_hover" --compare seed000 >> "$page"
cat examples/featuremap_notes.md >> "$page"
bin run campaigns/ganguli1995_forward.toml --out "$work/out" --progress none > /dev/null
printf '\n## 7. Feature map against seed 000 Tables 7-9 (mu = 0.3)\n\n' >> "$page"
bin featuremap "$work/out/ganguli1995_forward" --compare seed000 >> "$page"
cat examples/featuremap_forward_notes.md >> "$page"
run --example dynamic_stall_loops >> "$page"
run --example uh60a_trim >> "$page"
run --example seed002 -- --svg "$work/img" >> "$page"
cat examples/seed002_notes.md >> "$page"
cat examples/verification_ladder.md >> "$page"

if [[ "$check" == 1 ]]; then
  stale=0
  diff -u docs/validation.md "$page" || stale=1
  for f in "$work"/img/*.svg; do
    cmp -s "$f" "docs/img/$(basename "$f")" || { echo "docs/img/$(basename "$f") differs" >&2; stale=1; }
  done
  if [[ "$stale" == 0 ]]; then
    echo "docs/validation.md is up to date"
  else
    echo "docs/validation.md differs from what the code generates (run scripts/validation.sh)" >&2
    exit 1
  fi
else
  cp "$page" docs/validation.md
  cp "$work"/img/*.svg docs/img/
  echo "wrote docs/validation.md"
fi
