/* commands.h: one entry point per subcommand (src/cmd_NAME.c), listed in main.c's table. */
#ifndef GPM_COMMANDS_H
#define GPM_COMMANDS_H

int gpm_cmd_version(int argc, char **argv);

#endif
