#!/bin/sh
# Stand-in for gpmgm in the make-fragment tests (tests/mk/mk.sh): appends its command name to
# $MK_LOG and its whole command line to $MK_LOG.args, then writes a small file to its -o target
# (atomically, like gpmgm: temp file + rename) and one clip into its -d folder.
# MK_FAIL=CMD makes that command fail without writing anything.
set -u
cmd=$1
shift
echo "$cmd" >>"${MK_LOG:?}"
echo "$cmd $*" >>"$MK_LOG.args"
out='' dir='' in=''
while [ $# -gt 0 ]; do
    case $1 in
    -o) out=$2; shift ;;
    -d) dir=$2; shift ;;
    --actions) in=$2; shift ;;
    -*) ;;
    *) [ -n "$in" ] || in=$1 ;;
    esac
    shift
done
if [ "${MK_FAIL:-}" = "$cmd" ]; then
    echo "gpmgm $cmd: stand-in failure" >&2
    exit 1
fi
[ -r "$in" ] || { echo "gpmgm $cmd: cannot open '$in'" >&2; exit 1; }
if [ -n "$dir" ]; then
    mkdir -p "$dir" && echo "$cmd" >"$dir/walk-jog-0.bvh" || exit 1
fi
if [ -n "$out" ]; then
    { echo "$cmd"; head -c 200 "$in"; } >"$out.tmp" && mv "$out.tmp" "$out" || exit 1
fi
exit 0
