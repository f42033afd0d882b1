#!/usr/bin/env bash
# Build the report twice, in two fresh clones of HEAD in two different directories, and
# compare the hashes of every file under build/: results.json, the notebooks' fragments and
# run tokens, generated LaTeX, figures (and their provenance records), report.pdf, and the
# executed notebooks and their HTML (which must therefore carry neither the
# clone's path nor anything else that differs between builds).
# Uncommitted changes are not part of the check (it builds what is committed).
set -euo pipefail
root=$(git rev-parse --show-toplevel)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/bellman-repro.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
commit=$(git -C "$root" rev-parse HEAD)
echo "checking commit $commit in $tmp/{first,second}"
for name in first second; do
  git clone --quiet "$root" "$tmp/$name"
  git -C "$tmp/$name" checkout --quiet "$commit"
  echo "building $name clone ..."
  make -C "$tmp/$name" report > "$tmp/$name.log" 2>&1 || { tail -30 "$tmp/$name.log"; echo "build of the $name clone failed"; exit 1; }
  (cd "$tmp/$name/build" && find . -type f -print0 | sort -z | xargs -0 sha256sum) > "$tmp/$name.sha256"
done
if diff -u "$tmp/first.sha256" "$tmp/second.sha256"; then
  echo "reproducible: $(wc -l < "$tmp/first.sha256") artefacts identical byte for byte"
else
  echo "NOT reproducible: the artefacts above differ between the two builds"
  exit 1
fi
