/* The movie of a run (src/run/movie.c): an MP4 with one frame per snapshot
 * of the run directory, each the sheet at that step (the 3-D view of
 * plot/plot3d.h, or the view from straight above) beside the force curve
 * with a marker at that step.  The frames are drawn as PNG in memory and
 * piped to ffmpeg (Debian's, libx264, yuv420p), which writes FILE.tmp;
 * once ffmpeg has exited 0 the file is synced and renamed onto FILE. */
#ifndef DCONE_MOVIE_H
#define DCONE_MOVIE_H

#include <stdatomic.h>

#include "dcone/dcone.h"

/* The frame size [px] (even, as yuv420p needs). */
enum { DC_MOVIE_W = 1280, DC_MOVIE_H = 720 };

enum dc_movie_view { DC_MOVIE_VIEW_OBLIQUE, DC_MOVIE_VIEW_TOP };
/* The colour: the height z, or the circumferential stress S_pp (2PK, N/mm). */
enum dc_movie_field { DC_MOVIE_FIELD_Z, DC_MOVIE_FIELD_S_PP };

struct dc_movie_opts {
	const char *dir;         /* the run directory */
	const char *out;         /* the MP4; NULL: DIR/movie.mp4 */
	int force;               /* 1: replace an existing out */
	int fps;                 /* frames per second; 0: about 10 s of movie, from 2 to
	                            25 frames a second */
	enum dc_movie_view view;
	enum dc_movie_field field;
	const char *ffmpeg;      /* the program, found on PATH unless it holds a '/';
	                            NULL: "ffmpeg" */
	const atomic_int *stop;  /* NULL, or: once set, the movie stops after the frame
	                            it is drawing (ffmpeg ended, FILE.tmp removed) */
	/* Called after frame k (1..n) went to ffmpeg, and with k = 0 before the
	 * first; NULL: none. */
	void (*progress)(void *ctx, int k, int n);
	void *ctx;
};

/* Makes the movie.  DC_EEXIST if out exists and force is 0 (checked first,
 * and again when FILE.tmp is moved onto it: a file that appeared meanwhile
 * is kept); DC_EINTR when stopped; DC_EINVAL for a run without snapshots;
 * DC_EIO when ffmpeg cannot be started or fails (its exit status or
 * signal in err).  Whatever the failure, out is as it was and no FILE.tmp
 * is left.  *nframes and *fps (may be NULL) get the frames written and
 * their rate. */
int dc_movie_make(const struct dc_movie_opts *o, int *nframes, int *fps, char *err);

#endif /* DCONE_MOVIE_H */
