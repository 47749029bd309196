/* study_output.c — one output file of a study (rule F3 of study.c): written through the safe
 * writer and listed in the study's outputs for the folder's marker. Its own file so that
 * study.c (results.csv, study.txt) and study_table.c (the plots) both call down to it. */
#include "study/study_internal.h"
#include "core/ctx_internal.h"
#include "core/file_write.h"
#include <stdio.h>
#include <string.h>

int cvr__study_plain_name(const char *n)
{
    return *n && !strchr(n, '/') && strcmp(n, ".") && strcmp(n, "..") && strcmp(n, CVR__STUDY_MARKER) &&
           strlen(n) < 64;
}

int cvr__study_written(const cvr_study *s, const char *name)
{
    for (size_t i = 0; i < s->nouts; i++)
        if (!strcmp(s->outs[i], name)) return 1;
    return 0;
}

cvr_status cvr__study_put_file(cvr_study *s, const char *dir, const char *name, const void *data, size_t len)
{
    char path[4096];
    if (!cvr__study_plain_name(name) || snprintf(path, sizeof path, "%s/%s", dir, name) >= (int)sizeof path)
        return cvr__error(s->ctx, CVR_ERR_ARG, "study: bad output name '%s' in %s", name, dir);
    if (!cvr__study_written(s, name)) {
        if (s->nouts >= CVR__STUDY_MAX_OUTS)
            return cvr__error(s->ctx, CVR_ERR_STATE, "study: more than %d output files", CVR__STUDY_MAX_OUTS);
        snprintf(s->outs[s->nouts++], sizeof s->outs[0], "%s", name); /* listed before it exists (F3) */
    }
    return cvr__write_file(s->ctx, path, data, len);
}

