/* The manual pages and the bash completion of dcone, generated from the
 * tables the program itself answers -h from: the command table (main.c),
 * each command's -h text and the parameter table (src/params/params.c).  The
 * build runs 'dcone help --man' and 'dcone help --completion bash' into
 * build/man and build/completion (CMakeLists.txt), so the installed pages
 * can never say something else than -h. */
#ifndef DCONE_CLI_DOC_H
#define DCONE_CLI_DOC_H

#include <stdio.h>

#include "commands.h"

/* Writes the page dcone(1) (cmd NULL: the overview and the list of
 * commands) or dcone-CMD(1) in roff (man macros) to out.  Returns CLI_OK,
 * or CLI_FAIL with the error printed. */
int cli_doc_man(FILE *out, const struct dc_command *cmd);

/* Writes a bash completion script for dcone to out: the commands, each
 * command's options and, for the commands whose synopsis takes KEY=VALUE,
 * the parameter keys as "KEY=".  Returns CLI_OK, or CLI_FAIL. */
int cli_doc_completion_bash(FILE *out);

#endif /* DCONE_CLI_DOC_H */
