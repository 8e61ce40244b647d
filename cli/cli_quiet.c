/* PLplot writes some warnings straight to stderr (plwarn; PLPLOT_LIB="..."
 * for each of its data files it does not find where PLPLOT_LIB points,
 * before it takes the installed ones), and so do the font libraries under
 * its cairo devices (fontconfig: a FONTCONFIG_FILE it cannot load), and
 * PLplot 5.15 has no option that turns them off.  A figure is not an error
 * of the user's run, so dcone keeps the terminal clean: while a figure is
 * drawn, fd 2 points at /dev/null.  That is the process's stderr, so it is
 * the program's to do, through the library's guard around each figure
 * (dc_plot_set_guard, io.h; called with the library's figure lock held,
 * one figure at a time in the process).  A line another thread writes to
 * stderr in that time is lost: this program's signal thread writes one
 * only when a signal comes (cli_stop.c). */
#include "cli_quiet.h"
#include "plot/plot.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>


/* the dup of fd 2 while a figure is drawn, -1 if not redirected */
static int saved_err = -1;

static void quiet_enter(void *ctx)
{
	(void)ctx;
	fflush(stderr);
	int dn = open("/dev/null", O_WRONLY);
	if (dn >= 0) {
		saved_err = dup(STDERR_FILENO);
		if (saved_err >= 0)
			dup2(dn, STDERR_FILENO);
		close(dn);
	}
}

static void quiet_leave(void *ctx)
{
	(void)ctx;
	if (saved_err >= 0) {
		fflush(stderr);
		dup2(saved_err, STDERR_FILENO);
		close(saved_err);
		saved_err = -1;
	}
}

void cli_quiet_figures(void)
{
	const struct dc_plot_guard g = { quiet_enter, quiet_leave, NULL };
	dc_plot_set_guard(&g);
}
