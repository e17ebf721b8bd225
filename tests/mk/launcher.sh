#!/bin/sh
# Stand-in cluster launcher for the make-fragment tests (RUN=tests/mk/launcher.sh): records each
# call in $MK_LAUNCH_LOG, then runs it here, as `srun -N1 -n1` would run it on a node.
echo "$*" >>"${MK_LAUNCH_LOG:?}"
exec "$@"
