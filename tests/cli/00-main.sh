# The dispatcher: usage, help, unknown commands.
expect 2 "Usage: gpmgm COMMAND" "$G"
expect 0 "Usage: gpmgm COMMAND" "$G" --help
expect 2 "unknown command 'frobnicate'" "$G" frobnicate
expect 2 "unknown command" "$G" help frobnicate
expect 0 "^gpmgm " "$G" version
expect 0 "Usage: gpmgm version" "$G" help version
