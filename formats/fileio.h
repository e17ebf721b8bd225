/* fileio.h: whole-file input (gzip transparent) and atomic output.
 *
 * Every reader in formats/ takes its bytes from gpm_file_slurp, so `.gz` input works everywhere;
 * every writer builds its output in memory and hands it to gpm_file_save, so a target is either the
 * old file or the complete new one, never a partial file make could mistake for a result. */
#ifndef GPM_FILEIO_H
#define GPM_FILEIO_H

#include <stddef.h>
#include "util.h"

/* Largest input accepted (bytes after decompression); overridable for users with huge captures. */
#define GPM_FILE_MAX_DEFAULT ((size_t)2 << 30)
void gpm_file_set_max(size_t bytes);
size_t gpm_file_get_max(void);

/* Read the whole file at path (gzip or plain, detected from the bytes) into a NUL-terminated
 * buffer. On success *buf (free with free()) and *len are set and 0 is returned; on failure
 * GPM_EIO/GPM_ENOMEM/GPM_EDATA with a message naming the path. "-" reads standard input. */
int gpm_file_slurp(const char *path, char **buf, size_t *len) GPM_RESULT_USED;

/* Write data to path atomically: a hidden temp file ".NAME.tmp.XXXXXX" in the target's folder,
 * written, fsync'ed, closed and renamed onto the target; gzip-compressed when path ends in ".gz".
 * On failure the temp file is removed and the old target left intact. "-" writes standard output.
 * Test hook: when the environment variable GPM_TEST_KILL_AFTER_BYTES=N is set, the process kills
 * itself with SIGKILL after writing N bytes of the temp file (to test interrupted writes). */
int gpm_file_save(const char *path, const char *data, size_t len) GPM_RESULT_USED;

/* 1 when path names a gzip file by its suffix. */
int gpm_path_is_gz(const char *path);

/* The length of path without the suffix ext (e.g. ".bvh") when it ends in it after at least one
 * other character; strlen(path) otherwise. */
size_t gpm_path_stem_len(const char *path, const char *ext);
/* path with its suffix from replaced by to, or to appended when it does not end in from (the rule of
 * gpm_path_stem_len): "C.bvh" -> "C.tsv", a composed clip's timing report beside it. Free with
 * free(); NULL when out of memory (message recorded). */
char *gpm_path_swap_ext(const char *path, const char *from, const char *to);

#endif
