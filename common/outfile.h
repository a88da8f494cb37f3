/*
 * outfile.h - writing an output file safely, for every writer of the
 * suite (.eng, .rse, rig calibration, exports, plot scripts):
 *
 *   - the data goes to a new temporary file in the target's directory
 *     (created O_EXCL | O_NOFOLLOW, so nothing that exists is opened),
 *     is flushed and fsync'd, and only then renamed onto the target, so
 *     a crash leaves the old file or the new one, never half of one;
 *   - an existing target is replaced only with AD_OUT_FORCE (the
 *     command's --force); without it the final step is a rename that
 *     refuses to replace (renameat2 RENAME_NOREPLACE, or link + unlink),
 *     so a file created meanwhile is not clobbered either;
 *   - no symlink is followed: a symlink at the target is refused, or
 *     with AD_OUT_FORCE replaced by the file (the link, not what it
 *     points to) -- never written through;
 *   - an output that is the same file as one of the inputs (same device
 *     and inode, also through a symlink or a hard link) is refused even
 *     with AD_OUT_FORCE: `thrust run.csv --eng run.csv` must not destroy
 *     the measurement;
 *   - AD_OUT_UPDATE rewrites an existing file in place of itself (the rig
 *     file `calibrate` updates): a symlink is resolved and its target
 *     replaced, so the link stays a link to the updated file, with the
 *     file's permissions kept.
 *
 *   struct ad_out o;
 *   struct ad_out_opts oo = { .flags = force ? AD_OUT_FORCE : 0,
 *                             .inputs = &input, .n_inputs = 1 };
 *   if (ad_out_open(&o, path, &oo, err)) return err->code;
 *   fprintf(o.fp, ...);
 *   return ad_out_commit(&o, err);	// or ad_out_abort(&o)
 */
#ifndef AD_OUTFILE_H
#define AD_OUTFILE_H

#include <stddef.h>
#include <stdio.h>

#include "common/err.h"

enum ad_out_flags {
	AD_OUT_FORCE = 1u << 0,		/* replace an existing target (or a symlink there) */
	AD_OUT_UPDATE = 1u << 1,	/* the target exists: replace the file it is (through symlinks) */
};

struct ad_out_opts {
	unsigned flags;
	const char *const *inputs;	/* files the output must not be */
	size_t n_inputs;
};

struct ad_out {
	FILE *fp;		/* write here */
	/* private */
	char *target;		/* what the temporary file becomes */
	char *tmp;
	unsigned flags;
	int keep_mode;		/* AD_OUT_UPDATE: the target's permissions */
	unsigned mode;
};

/*
 * Checks the target against opts (above) and creates the temporary file.
 * opts may be NULL (no flags, no inputs). Refusals are AD_ERR_ARG with a
 * message naming path and the reason; I/O failures AD_ERR_IO.
 */
int ad_out_open(struct ad_out *o, const char *path, const struct ad_out_opts *opts,
		struct ad_error *err);
/* Flushes, fsyncs, renames onto the target and fsyncs its directory; o is done either way. */
int ad_out_commit(struct ad_out *o, struct ad_error *err);
/* Flushes what was written to the temporary file (to check it before the commit). */
int ad_out_flush(struct ad_out *o, struct ad_error *err);
/* The temporary file's name while o is open (to read it back before the commit). */
const char *ad_out_tmp_path(const struct ad_out *o);
/* Removes the temporary file; o is done. Safe on an o that failed to open. */
void ad_out_abort(struct ad_out *o);

/*
 * The refusals of ad_out_open alone, for a writer that must create its
 * final name directly (the run-file writer: see runfile.h): 0 or AD_ERR_ARG.
 */
int ad_out_check(const char *path, const struct ad_out_opts *opts, struct ad_error *err);

/* fsync of the directory holding path (best effort: some file systems refuse it). */
void ad_out_sync_dir(const char *path);

#endif
