/* xmlcheck.c — the tests' XML checks (xmlcheck.h), by expat. */
#include "support/xmlcheck.h"
#include <expat.h>
#include <stdio.h>
#include <stdlib.h>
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

/* ---- xml_text_items ---- */

typedef struct xi_frame {
    double font_size;
    int anchor, bold, monospace, legend_entry, in_legend;
} xi_frame;

typedef struct xi {
    xml_text_item *items;
    int max, count;
    int depth;
    xi_frame st[XC_DEPTH];
    int entries;       /* legend entries seen */
    int text_depth;    /* depth of the <text> being collected, 0 none */
    size_t used;
} xi;

static void XMLCALL xi_start(void *ud, const XML_Char *name, const XML_Char **atts)
{
    xi *x = ud;
    xi_frame f = x->depth > 0 ? x->st[x->depth - 1 < XC_DEPTH ? x->depth - 1 : XC_DEPTH - 1]
                              : (xi_frame){16, 0, 0, 0, -1, 0};
    const char *v;
    if ((v = attr_of(atts, "font-size"))) f.font_size = strtod(v, NULL);
    if ((v = attr_of(atts, "text-anchor"))) f.anchor = !strcmp(v, "middle") ? 1 : !strcmp(v, "end") ? 2 : 0;
    if ((v = attr_of(atts, "font-weight"))) f.bold = !strcmp(v, "bold");
    if ((v = attr_of(atts, "font-family"))) f.monospace = !strcmp(v, "monospace");
    const char *cls = attr_of(atts, "class");
    if (cls && !strcmp(name, "g") && !strcmp(cls, "legend")) f.in_legend = 1;
    if (cls && !strcmp(name, "g") && !strcmp(cls, "legend-entry")) f.legend_entry = x->entries++;
    if (x->depth < XC_DEPTH) x->st[x->depth] = f;
    x->depth++;
    if (!strcmp(name, "text") && x->text_depth == 0) {
        if (x->count < x->max) {
            xml_text_item *it = &x->items[x->count];
            memset(it, 0, sizeof *it);
            snprintf(it->cls, sizeof it->cls, "%s", cls ? cls : "");
            if ((v = attr_of(atts, "x"))) it->x = strtod(v, NULL);
            if ((v = attr_of(atts, "y"))) it->y = strtod(v, NULL);
            it->font_size = f.font_size;
            it->anchor = f.anchor;
            it->bold = f.bold;
            it->monospace = f.monospace;
            it->legend_entry = f.legend_entry;
            it->in_legend = f.in_legend;
            if ((v = attr_of(atts, "transform"))) {
                it->rotated = sscanf(v, "translate(%lf,%lf) rotate(-90)", &it->tx, &it->ty) == 2 &&
                                      strstr(v, "rotate(-90)")
                                  ? 1
                                  : -1;
            }
        }
        x->text_depth = x->depth;
        x->used = 0;
    }
}

static void XMLCALL xi_end(void *ud, const XML_Char *name)
{
    (void)name;
    xi *x = ud;
    if (x->text_depth == x->depth) {
        x->text_depth = 0;
        x->count++;
    }
    x->depth--;
}

static void XMLCALL xi_chars(void *ud, const XML_Char *s, int len)
{
    xi *x = ud;
    if (!x->text_depth || x->count >= x->max) return;
    xml_text_item *it = &x->items[x->count];
    size_t n = (size_t)len, room = sizeof it->text - 1 - x->used;
    if (n > room) n = room;
    memcpy(it->text + x->used, s, n);
    x->used += n;
    it->text[x->used] = '\0';
}

int xml_text_items(const char *doc, xml_text_item *items, int max)
{
    if (!doc) return -1;
    XML_Parser p = XML_ParserCreate(NULL);
    if (!p) return -1;
    xi *x = calloc(1, sizeof *x);
    if (!x) {
        XML_ParserFree(p);
        return -1;
    }
    x->items = items;
    x->max = items ? max : 0;
    XML_SetUserData(p, x);
    XML_SetElementHandler(p, xi_start, xi_end);
    XML_SetCharacterDataHandler(p, xi_chars);
    int ok = XML_Parse(p, doc, (int)strlen(doc), 1) != XML_STATUS_ERROR;
    int n = x->count;
    XML_ParserFree(p);
    free(x);
    return ok ? n : -1;
}
