/* dcone movie: the MP4 of a run's pull from its snapshots (run/movie.h):
 * options, the progress line and SIGINT here; the frames and ffmpeg in the
 * library. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dcone/dcone.h"
#include "run/movie.h"

#include "cli_stop.h"
#include "cli_util.h"
#include "commands.h"

static const char usage[] =
	"usage: dcone movie DIR [-o FILE] [--view oblique|top] [--field z|S_pp] [--fps N]\n"
	"                   [--force] [-q]\n"
	"\n"
	"Makes an MP4 of the pull from the run in DIR: one frame per snapshot\n"
	"(DIR/snapshots; a run with dump_every = 1 gives a frame per load step), each\n"
	"the sheet at that step in 3-D, shaded, with the ring and the clamp, beside the\n"
	"force curve with a marker at the step.  1280 x 720 pixels, H.264 (libx264,\n"
	"yuv420p), encoded by ffmpeg (Debian's package ffmpeg, found on PATH).  The\n"
	"colour scale and the view are the same in every frame.  The movie is written\n"
	"to FILE.tmp and renamed onto FILE once ffmpeg has succeeded: a failed or\n"
	"interrupted movie leaves FILE as it was and no FILE.tmp.\n"
	"\n"
	"  -o, --output FILE   the movie (default DIR/movie.mp4); an existing FILE is\n"
	"                      not replaced without --force (exit 2)\n"
	"      --view V        oblique: the sheet seen from 32 degrees above its plane\n"
	"                      (default); top: from straight above\n"
	"      --field F       colour by z: the height (default), or S_pp: the\n"
	"                      circumferential stress S_phiphi [N/mm], on a scale to the\n"
	"                      98 % quantile of |S_phiphi| over the frames\n"
	"      --fps N         frames per second (default: about 10 s of movie, from 2\n"
	"                      to 25 frames a second)\n"
	"      --force         replace FILE if it exists\n"
	"  -q, --quiet         no progress line\n"
	"  -h, --help          show this help\n"
	"\n"
	"Exit status: 0 written, 1 failed (ffmpeg missing or failing, a bad run\n"
	"directory, a write error), 2 a bad command line or FILE exists, 130/143/129\n"
	"interrupted by SIGINT/SIGTERM/SIGHUP (nothing written).\n";

static const char stop_msg[] =
	"\ndcone movie: stopping after this frame (press Ctrl-C again to stop at once)\n";

/* The progress line: rewritten in place on a terminal, else one line
 * about every second (and the last frame's). */
struct movie_ui {
	int quiet, tty, shown;
	double start, last;
};

static void on_progress(void *ctx, int k, int n)
{
	struct movie_ui *u = ctx;
	if (u->quiet)
		return;
	double now = dc_now_seconds();
	if (k == 0) {
		u->start = now;
		u->last = now;
	}
	if (!u->tty && k > 0 && k < n && now - u->last < 1.0)
		return;
	u->last = now;
	char el[32];
	cli_fmt_clock(now - u->start, el, sizeof el);
	fprintf(stderr, "%smovie: frame %d/%d  %s elapsed%s", u->tty ? "\r\033[K" : "", k, n, el,
	        u->tty ? "" : "\n");
	u->shown = u->tty;
}

static int parse_choice(const char *opt, const char *v, const char *a, const char *b, int *out)
{
	if (strcmp(v, a) == 0)
		*out = 0;
	else if (strcmp(v, b) == 0)
		*out = 1;
	else
		return cli_usage_error("movie", "%s '%s' must be %s or %s. See 'dcone movie -h'.", opt,
		                       v, a, b);
	return CLI_OK;
}

int cmd_movie(int argc, char **argv)
{
	enum { OPT_VIEW = 256, OPT_FIELD, OPT_FPS, OPT_FORCE };
	static const struct option opts[] = {
		{ "output", required_argument, NULL, 'o' },
		{ "view", required_argument, NULL, OPT_VIEW },
		{ "field", required_argument, NULL, OPT_FIELD },
		{ "fps", required_argument, NULL, OPT_FPS },
		{ "force", no_argument, NULL, OPT_FORCE },
		{ "quiet", no_argument, NULL, 'q' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	struct dc_movie_opts mo = { .fps = 0 };
	struct movie_ui u = { 0 };
	int c, view = 0, field = 0, st;
	char *end;

	opterr = 0;
	while ((c = getopt_long(argc, argv, ":ho:q", opts, NULL)) != -1) {
		switch (c) {
		case 'o': mo.out = optarg; break;
		case OPT_VIEW:
			if ((st = parse_choice("--view", optarg, "oblique", "top", &view)) != CLI_OK)
				return st;
			break;
		case OPT_FIELD:
			if ((st = parse_choice("--field", optarg, "z", "S_pp", &field)) != CLI_OK)
				return st;
			break;
		case OPT_FPS: {
			long v = strtol(optarg, &end, 10);
			if (end == optarg || *end || v < 1 || v > 240)
				return cli_usage_error("movie", "--fps '%s' must be a whole number from 1 "
				                       "to 240", optarg);
			mo.fps = (int)v;
			break;
		}
		case OPT_FORCE: mo.force = 1; break;
		case 'q': u.quiet = 1; break;
		case 'h': fputs(usage, stdout); return CLI_OK;
		default: return cli_getopt_error("movie", c, argv, opts);
		}
	}
	if (argc - optind != 1)
		return cli_usage_error("movie", "expected one run directory. See 'dcone movie -h'.");
	mo.dir = argv[optind];
	mo.view = view ? DC_MOVIE_VIEW_TOP : DC_MOVIE_VIEW_OBLIQUE;
	mo.field = field ? DC_MOVIE_FIELD_S_PP : DC_MOVIE_FIELD_Z;
	u.tty = isatty(STDERR_FILENO);
	mo.progress = on_progress;
	mo.ctx = &u;

	struct cli_stop stop;
	st = cli_stop_start(&stop, "movie", stop_msg);   /* before PLplot starts a thread */
	if (st != CLI_OK)
		return st;
	mo.stop = &stop.sig;
	char err[DC_ERRLEN];
	int nframes = 0, fps = 0;
	int rc = dc_movie_make(&mo, &nframes, &fps, err);
	if (u.shown)
		fputs("\n", stderr);
	cli_stop_end(&stop);
	if (rc == DC_EINTR) {
		fprintf(stderr, "dcone movie: %s (%s)\n", err, cli_stop_name(&stop));
		return cli_stop_status(&stop);
	}
	if (rc == DC_EEXIST)
		return cli_usage_error("movie", "%s", err);
	if (rc != DC_OK)
		return cli_error("movie", "%s", err);
	printf("movie written to %s%s: %d frames, %d x %d, %d fps\n", mo.out ? mo.out : mo.dir,
	       mo.out ? "" : "/movie.mp4", nframes, DC_MOVIE_W, DC_MOVIE_H, fps);
	return CLI_OK;
}
