/* xmlcheck.h — XML checks for the tests, by expat (the study plots' SVG, later XML input).
 * Every function parses the whole NUL-terminated document; element and attribute names are
 * compared exactly as written (no namespace processing: <svg xmlns="..."> is element "svg"). */
#ifndef CVR_XMLCHECK_H
#define CVR_XMLCHECK_H
#include <stddef.h>

/* 1 when doc is well-formed XML; else 0 with "line L, column C: expat's message" in err
 * (err may be NULL; errlen its size). */
int xml_wellformed(const char *doc, char *err, size_t errlen);
/* How many elements named `element` (NULL: any) have attribute `attr` equal to `value`
 * (attr NULL: every such element counts; value NULL: the attribute present with any value).
 * -1 when doc is not well-formed. */
int xml_count(const char *doc, const char *element, const char *attr, const char *value);
/* The same count, only among the descendants of elements named `outer` (NULL: any) whose
 * attribute outer_attr equals outer_value, e.g. the markers of one plot series:
 * xml_count_in(doc, "g", "data-series", "raycast", NULL, "class", "marker"). -1: not well-formed. */
int xml_count_in(const char *doc, const char *outer, const char *outer_attr, const char *outer_value,
                 const char *element, const char *attr, const char *value);
/* Attribute `want` of the n-th (from 0) element named `element` that has attr == value (attr
 * NULL: any such element), copied into out (outlen bytes, truncated, NUL-terminated). Returns 1
 * when found, 0 when not (or the element lacks `want`), -1 when doc is not well-formed. */
int xml_attr(const char *doc, const char *element, const char *attr, const char *value, int n,
             const char *want, char *out, size_t outlen);
/* The character data (entities decoded, UTF-8) of the n-th (from 0) element named `element`,
 * its descendants' text included, into out as xml_attr does. 1 found, 0 not, -1 not well-formed. */
int xml_text(const char *doc, const char *element, int n, char *out, size_t outlen);

/* One drawn <text> of an SVG document with what it inherits (for the plots' readability checks). */
typedef struct xml_text_item {
    char text[1024];    /* its character data (tspans included), UTF-8, truncated */
    char cls[32];       /* its class attribute ("" when none) */
    double x, y;        /* its x and y attributes (0 when absent) */
    double font_size;   /* font-size, inherited (16 when nowhere set, as browsers do) */
    int anchor;         /* text-anchor, inherited: 0 start, 1 middle, 2 end */
    int bold;           /* font-weight bold, inherited */
    int monospace;      /* font-family monospace, inherited */
    int rotated;        /* transform="translate(TX,TY) rotate(-90)" (then tx, ty); other transforms: -1 */
    double tx, ty;
    int legend_entry;   /* ordinal (from 0) of the enclosing <g class="legend-entry">, -1 outside one */
    int in_legend;      /* inside <g class="legend"> */
} xml_text_item;
/* Every <text> of doc in document order into items[0..max); returns how many there are (may be
 * more than max: only max are filled), -1 when doc is not well-formed. */
int xml_text_items(const char *doc, xml_text_item *items, int max);
#endif
