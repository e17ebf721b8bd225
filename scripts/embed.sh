#!/bin/sh
# embed.sh FILE SYMBOL: print a C file defining `const char SYMBOL[]` (NUL-terminated) and
# `const unsigned long SYMBOL_len` with FILE's bytes, so data files of record (the model schema)
# ship inside the binary without a second copy in the source tree.
set -eu
f=$1; sym=$2
printf '/* generated from %s by scripts/embed.sh; do not edit */\n' "$f"
printf 'const char %s[] = {\n' "$sym"
od -An -v -tx1 "$f" | awk '{ s = ""; for (i = 1; i <= NF; i++) s = s "0x" $i ","; print s }'
printf '0x00};\nconst unsigned long %s_len = sizeof %s - 1;\n' "$sym" "$sym"
