/* The figures' silence on the terminal (cli_quiet.c). */
#ifndef DCONE_CLI_QUIET_H
#define DCONE_CLI_QUIET_H

/* From now on, stderr (fd 2) points at /dev/null while the library draws a
 * figure, in this process and the sweep points it forks. */
void cli_quiet_figures(void);

#endif
