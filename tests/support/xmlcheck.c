/* xmlcheck.c — the tests' XML checks (xmlcheck.h), by expat. */
#include "support/xmlcheck.h"
#include <expat.h>
#include <stdio.h>
#include <string.h>

#define XC_DEPTH 256

typedef struct xc {
    /* what to look for */
    const char *element, *attr, *value;
    const char *outer, *outer_attr, *outer_value;
    const char *want;
    int n;
    /* results and state */
    int count;
    int depth;
    int inside;          /* depth of the outermost matching outer element, 0 when none */
    char *out;
    size_t outlen, outused;
    int found;
    int text_depth;      /* collecting character data while depth >= text_depth > 0 */
} xc;

static const char *attr_of(const char **atts, const char *name)
{
    for (int i = 0; atts[i]; i += 2)
        if (!strcmp(atts[i], name)) return atts[i + 1];
    return NULL;
}

static int matches(const char *name, const char **atts, const char *element, const char *attr, const char *value)
{
    if (element && strcmp(name, element)) return 0;
    if (!attr) return 1;
    const char *v = attr_of(atts, attr);
    return v && (!value || !strcmp(v, value));
}

static void copy_out(xc *x, const char *s, size_t n)
{
    if (!x->out || x->outlen == 0) return;
    size_t room = x->outlen - 1 - x->outused;
    if (n > room) n = room;
    memcpy(x->out + x->outused, s, n);
    x->outused += n;
    x->out[x->outused] = '\0';
}

static void XMLCALL on_start(void *ud, const XML_Char *name, const XML_Char **atts)
{
    xc *x = ud;
    x->depth++;
    int in_scope = !x->outer_attr && !x->outer ? 1 : x->inside > 0;
    if (in_scope && matches(name, atts, x->element, x->attr, x->value)) {
        if (x->want) { /* xml_attr */
            if (x->count == x->n && !x->found) {
                const char *v = attr_of(atts, x->want);
                if (v) {
                    copy_out(x, v, strlen(v));
                    x->found = 1;
                } else {
                    x->found = -2; /* the element, without the attribute */
                }
            }
        }
        x->count++;
    }
    if ((x->outer || x->outer_attr) && !x->inside && matches(name, atts, x->outer, x->outer_attr, x->outer_value))
        x->inside = x->depth;
}

static void XMLCALL on_end(void *ud, const XML_Char *name)
{
    (void)name;
    xc *x = ud;
    if (x->inside == x->depth) x->inside = 0;
    if (x->text_depth == x->depth) x->text_depth = -1; /* done */
    x->depth--;
}

/* xml_text's handlers */
static void XMLCALL on_start_text(void *ud, const XML_Char *name, const XML_Char **atts)
{
    (void)atts;
    xc *x = ud;
    x->depth++;
    if (x->text_depth == 0 && !strcmp(name, x->element)) {
        if (x->count == x->n) {
            x->text_depth = x->depth;
            x->found = 1;
        }
        x->count++;
    }
}

static void XMLCALL on_chars(void *ud, const XML_Char *s, int len)
{
    xc *x = ud;
    if (x->text_depth > 0 && x->depth >= x->text_depth) copy_out(x, s, (size_t)len);
}

/* Parse doc with x as the handlers' data; 1 well-formed, 0 not (message into err). */
static int run(const char *doc, xc *x, int text, char *err, size_t errlen)
{
    XML_Parser p = XML_ParserCreate(NULL);
    if (!p) {
        if (err && errlen) snprintf(err, errlen, "XML_ParserCreate failed");
        return 0;
    }
    XML_SetUserData(p, x);
    if (text) {
        XML_SetElementHandler(p, on_start_text, on_end);
        XML_SetCharacterDataHandler(p, on_chars);
    } else {
        XML_SetElementHandler(p, on_start, on_end);
    }
    size_t len = strlen(doc);
    int ok = 1;
    /* expat takes an int length: feed big documents in pieces */
    const char *at = doc;
    do {
        size_t piece = len > (1u << 30) ? (1u << 30) : len;
        if (XML_Parse(p, at, (int)piece, piece == len) == XML_STATUS_ERROR) {
            ok = 0;
            if (err && errlen)
                snprintf(err, errlen, "line %lu, column %lu: %s", (unsigned long)XML_GetCurrentLineNumber(p),
                         (unsigned long)XML_GetCurrentColumnNumber(p), XML_ErrorString(XML_GetErrorCode(p)));
            break;
        }
        at += piece;
        len -= piece;
    } while (len > 0);
    XML_ParserFree(p);
    return ok;
}

int xml_wellformed(const char *doc, char *err, size_t errlen)
{
    if (err && errlen) err[0] = '\0';
    if (!doc) {
        if (err && errlen) snprintf(err, errlen, "NULL document");
        return 0;
    }
    xc x;
    memset(&x, 0, sizeof x);
    return run(doc, &x, 0, err, errlen);
}

int xml_count(const char *doc, const char *element, const char *attr, const char *value)
{
    return xml_count_in(doc, NULL, NULL, NULL, element, attr, value);
}

int xml_count_in(const char *doc, const char *outer, const char *outer_attr, const char *outer_value,
                 const char *element, const char *attr, const char *value)
{
    if (!doc) return -1;
    xc x;
    memset(&x, 0, sizeof x);
    x.element = element;
    x.attr = attr;
    x.value = value;
    x.outer = outer;
    x.outer_attr = outer_attr;
    x.outer_value = outer_value;
    if (!run(doc, &x, 0, NULL, 0)) return -1;
    return x.count;
}

int xml_attr(const char *doc, const char *element, const char *attr, const char *value, int n,
             const char *want, char *out, size_t outlen)
{
    if (out && outlen) out[0] = '\0';
    if (!doc || !want) return -1;
    xc x;
    memset(&x, 0, sizeof x);
    x.element = element;
    x.attr = attr;
    x.value = value;
    x.want = want;
    x.n = n;
    x.out = out;
    x.outlen = outlen;
    if (!run(doc, &x, 0, NULL, 0)) return -1;
    return x.found == 1;
}

int xml_text(const char *doc, const char *element, int n, char *out, size_t outlen)
{
    if (out && outlen) out[0] = '\0';
    if (!doc || !element) return -1;
    xc x;
    memset(&x, 0, sizeof x);
    x.element = element;
    x.n = n;
    x.out = out;
    x.outlen = outlen;
    if (!run(doc, &x, 1, NULL, 0)) return -1;
    return x.found == 1;
}
