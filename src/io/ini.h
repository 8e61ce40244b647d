/* INI files read line by line with inih, for the case files (params_ini.c) and
 * the sweep plans (plan.c): private to libdcone.
 *
 * The file is read whole (at most DC_INI_FILE_MAX bytes, no NUL bytes) and
 * served to inih one line at a time, so that the handler knows the line
 * number (Debian's libinih is built without INI_HANDLER_LINENO).  Leading
 * blanks are dropped (an indented key is a key, not the continuation of
 * the value before it: dcone has no multi-line values); a line longer than
 * inih's buffer is an error.  Comments: lines starting with ';' or '#', and
 * the rest of a line after " ;". */
#ifndef DCONE_IO_INI_H
#define DCONE_IO_INI_H

#include <stddef.h>

enum { DC_INI_FILE_MAX = 1 << 20 };

/* Called for every KEY = VALUE (section "" before the first [section])
 * and, with key NULL and the line of the [section], before the first key
 * of each new section (a section without keys is not seen).  Returns DC_OK, or an error
 * code with a message in err (DC_ERRLEN) that names path and line. */
typedef int (*dc_ini_fn)(void *ctx, const char *section, const char *key,
                         const char *value, int line, char *err);

/* Parses path (what: "case file", "plan", for messages).  The first error
 * by line wins: the handler's, or "PATH line N: expected 'KEY = VALUE' or
 * '[section]', got '...'".  DC_EIO: the file cannot be read.  If text is
 * not NULL it receives the file's bytes (malloc'd, NUL-terminated; free())
 * and *len their count. */
int dc_ini_parse(const char *path, const char *what, dc_ini_fn fn, void *ctx,
                 char **text, size_t *len, char *err);

#endif /* DCONE_IO_INI_H */
