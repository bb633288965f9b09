/* files.c -- whole-file reads, write-then-rename files and directories. */
#include "headless.h"

#include <errno.h>
#include <sys/stat.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void say(char *msg, size_t len, const char *fmt, const char *a, const char *b)
{
    if (msg && len) snprintf(msg, len, fmt, a, b);
}

char *hl_read_file(const char *path, size_t max_bytes, int text, size_t *len, char *msg,
                   size_t msg_len)
{
    return vl_front_read_file(path, max_bytes, text, len, msg, msg_len);
}

int hl_atomic_open(hl_atomic *a, const char *path, char *msg, size_t msg_len)
{
    memset(a, 0, sizeof a[0]);
    if (snprintf(a->path, sizeof a->path, "%s", path) >= (int)sizeof a->path ||
        snprintf(a->tmp, sizeof a->tmp, "%s.tmp.%ld", path, (long)getpid()) >= (int)sizeof a->tmp) {
        say(msg, msg_len, "cannot write %s: %s", path, "path too long");
        return -1;
    }
    a->f = fopen(a->tmp, "wb");
    if (!a->f) {
        say(msg, msg_len, "cannot write %s: %s", a->tmp, strerror(errno));
        return -1;
    }
    return 0;
}

int hl_atomic_close(hl_atomic *a, int discard, char *msg, size_t msg_len)
{
    if (!a->f) return -1;
    int bad = ferror(a->f);
    bad |= fclose(a->f) != 0;
    a->f = NULL;
    if (discard || bad) {
        if (bad) say(msg, msg_len, "cannot write %s: %s", a->tmp, "write error (disk full?)");
        remove(a->tmp);
        return -1;
    }
    if (rename(a->tmp, a->path) != 0) {
        say(msg, msg_len, "cannot rename into %s: %s", a->path, strerror(errno));
        remove(a->tmp);
        return -1;
    }
    return 0;
}

int hl_make_dirs(const char *dir)
{
    char p[4096];
    snprintf(p, sizeof p, "%s", dir);
    for (char *s = p + 1; *s; s++) {
        if (*s != '/') continue;
        *s = '\0';
        if (mkdir(p, 0777) != 0 && errno != EEXIST) return -1;
        *s = '/';
    }
    return mkdir(p, 0777) != 0 && errno != EEXIST ? -1 : 0;
}
