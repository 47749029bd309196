#!/bin/sh
# man.sh CVR VERSION — writes the cvr(1) man page (roff) to stdout from the CLI's own help:
# `cvr --help` for the synopsis, the description and the command list, `cvr help COMMAND` for
# each subcommand's section. The man page has no text of its own beyond the section headings
# and the closing EXIT STATUS, ENVIRONMENT and SEE ALSO sections, so it cannot drift from
# `cvr help`; this script only decides how each line of help is typeset.
#
# Help text conventions it relies on (tests/test_man.c checks the result):
#   usage:        a line "usage: cvr ..." and the indented lines after it, up to a blank or
#                 unindented line, are the usage block: "usage: " dropped, no-fill, the command
#                 bold; a line too long for the page is broken before a top-level [..], (..),
#                 option or "| ALT", aligned under the first argument (as the help aligns them).
#   heading:      a short unindented line of words ending in ':' ("view:", "grid (one of):").
#   option:       an indented line starting with '-': the option and its arguments, two or more
#                 spaces, its text ("  --zoom F   1 = ..."); where the option is too long for the
#                 column, one space and a text that starts with a lower-case word. Deeper-indented
#                 lines after it continue the text (joined, filled).
#   item:         an indented word, two or more spaces, its text ("  depthless    each ..."):
#                 typeset like an option. Inside an option's text, such a line followed by a
#                 deeper-indented one starts a nested list (render --blend).
#   indented:     other indented lines: a filled, indented block (no-fill where the lines have
#                 columns, two or more spaces inside).
#   prose:        other unindented lines: paragraphs, blank lines between them.
# A list whose items are all one line, with tags that fit the help's column (and, for options,
# texts that fit one line of the page), is typeset compactly at that column; other word lists as
# .TP entries at the help's column, other option lists as .TP entries with the text under the tag.
# Options and item words are bold, options never hyphenated; the roff is ASCII only (other
# characters as \[uXXXX]), and the date is SOURCE_DATE_EPOCH's (default 1970-01-01), never today.
set -eu
CVR=$1
VERSION=$2
epoch=${SOURCE_DATE_EPOCH:-0}
DATE=$(date -u -d "@$epoch" +%Y-%m-%d 2>/dev/null || date -u -r "$epoch" +%Y-%m-%d 2>/dev/null ||
       echo 1970-01-01)
help=$("$CVR" --help)
commands=$(printf '%s\n' "$help" | sed -n 's/^  \([a-z][a-z]*\)  .*/\1/p' | grep -v '^help$')

# convert one help text (stdin) to man source; bytes, not characters (LC_ALL=C), so that every
# awk decodes UTF-8 the same way
conv() {
    LC_ALL=C awk -v W=71 '
    BEGIN { for (i = 128; i < 256; i++) B[sprintf("%c", i)] = i }
    { sub(/\r$/, ""); L[++n] = $0 }

    function ind(s) { match(s, /^ */); return RLENGTH }
    function blank(s) { return s ~ /^[ \t]*$/ }
    function trim(s) { sub(/^ +/, "", s); sub(/ +$/, "", s); return s }
    function spaces(k,   s) { s = ""; while (k-- > 0) s = s " "; return s }

    # roff-escape a string: backslash, hyphen (as \-, the ASCII minus options are typed with),
    # and every non-ASCII character (UTF-8) as \[uXXXX]
    function esc(s,   out, i, j, c, b, cp, nb) {
        out = ""
        for (i = 1; i <= length(s); i++) {
            c = substr(s, i, 1)
            if (c == "\\") out = out "\\e"
            else if (c == "-") out = out "\\-"
            else if (c in B) {
                b = B[c]
                if (b >= 240) { cp = b - 240; nb = 3 } else if (b >= 224) { cp = b - 224; nb = 2 }
                else if (b >= 192) { cp = b - 192; nb = 1 } else { cp = 65533; nb = 0 }
                for (j = 1; j <= nb; j++) {
                    c = substr(s, i + j, 1)
                    if (!(c in B) || B[c] >= 192) break
                    cp = cp * 64 + B[c] - 128
                }
                if (j <= nb) cp = 65533
                i += j - 1
                out = out sprintf("\\[u%04X]", cp)
            } else out = out c
        }
        return out
    }
    # escape a string and mark its option words ("-o", "--band-cycle" at a word start): bold and
    # never hyphenated (bold = 1: tags), bold (bold = 2: usage, no-fill) or only never hyphenated
    # (bold = 0: prose; long options only)
    function fmt(s, bold,   out, plain, i, j, c, p, w) {
        out = ""; plain = ""
        for (i = 1; i <= length(s); i++) {
            c = substr(s, i, 1); p = i > 1 ? substr(s, i - 1, 1) : " "
            if (c == "-" && index(" [(|,\047\"", p) > 0 && substr(s, i + 1, 1) ~ /[-A-Za-z0-9]/ &&
                (bold || substr(s, i + 1, 1) == "-")) {
                for (j = i + 1; j <= length(s) && substr(s, j, 1) ~ /[-A-Za-z0-9]/; j++) ;
                w = substr(s, i, j - i)
                if (w ~ /[A-Za-z0-9]/) {
                    out = out esc(plain) (bold ? "\\fB" (bold == 1 ? "\\%" : "") esc(w) "\\fR" : "\\%" esc(w))
                    plain = ""; i = j - 1; continue
                }
            }
            plain = plain c
        }
        return out esc(plain)
    }
    # print a text line, protected from being read as a request
    function put(s) { if (s ~ /^[.\047]/) s = "\\&" s; print s }
    # print lines a..b trimmed, as filled text: a line ending in a letter and "-" runs on into
    # the next without a space (a word split by the help text, "Gouraud-" "interpolated")
    function text(a, b, first,   i, s, acc) {
        acc = first
        for (i = a; i <= b; i++) {
            s = trim(L[i])
            if (acc == "") { acc = s; continue }
            if (acc ~ /[A-Za-z]-$/ && s ~ /^[a-z]/) { acc = acc s; continue }
            put(fmt(acc, 0)); acc = s
        }
        if (acc != "") put(fmt(acc, 0))
    }

    function heading(s) { return s ~ /^[A-Za-z][A-Za-z0-9 ()\/-]*:$/ && length(s) <= 40 }
    # item at line m (indent > 0): sets TAG, TXT (text on the tag line) and COL (its column);
    # returns 1 for an option, 2 for a word item, 0 for neither
    function item(m,   s, k, c, nt, t, x, tag) {
        s = L[m]; k = ind(s); if (k == 0) return 0
        c = substr(s, k + 1)
        if (c !~ /^-/ && c !~ /^[a-z][a-z0-9-]*   *[^ ]/) return 0
        if (match(c, /   */)) {
            TAG = substr(c, 1, RSTART - 1); TXT = substr(c, RSTART + RLENGTH)
            COL = k + RSTART + RLENGTH - 1
            return c ~ /^-/ ? 1 : 2
        }
        # an option too long for its column: the option, its upper-case arguments, one space
        nt = split(c, t, " "); x = 1; tag = t[1]
        if (tag ~ /,$/ && nt > 1) tag = tag " " t[++x]
        while (x < nt && t[x + 1] ~ /[A-Z]/ && t[x + 1] !~ /[a-wyz]/) tag = tag " " t[++x]
        TAG = tag; TXT = trim(substr(c, length(tag) + 1)); COL = k + length(tag) + 1
        return 1
    }
    # the extent of the item at line m with indent k: the last line of its text
    function body_end(m, k,   j) {
        for (j = m + 1; j <= n && !blank(L[j]) && ind(L[j]) > k; j++) ;
        return j - 1
    }
    # a nested list item: a word item inside the text of an item, followed by deeper lines
    function nested(m, last) {
        return m < last && item(m) == 2 && !blank(L[m + 1]) && ind(L[m + 1]) > ind(L[m])
    }

    # a run of items at indent k from line m (items at nested level inside [.., last]);
    # returns the line after it
    function inrun(j, k, last, nest) {
        if (j > last || blank(L[j]) || ind(L[j]) != k) return 0
        return nest ? (nested(j, last) ? 2 : 0) : item(j)
    }
    function list(m, k, last, nest,   j, e, compact, kind, tag, txt, col, w, nw) {
        # compact, at the help column: items of one line, tags within the column (options: and
        # texts that fit on one line of the page)
        compact = 1; nw = 0
        for (j = m; inrun(j, k, last, nest); j = e + 1) {
            e = body_end(j, k); w = COL - k
            if (e > j || length(TAG) >= w || w > 24 || (item(j) == 1 && length(TXT) > W - w))
                compact = 0
            if (w > nw) nw = w
        }
        if (compact) { print ".PP"; print ".PD 0" }
        while ((kind = inrun(m, k, last, nest))) {
            tag = TAG; txt = TXT; col = COL; e = body_end(m, k); if (e > last) e = last
            if (compact) print ".TP " nw "n"; else if (kind == 2) print ".TP " (col - k) "n"
            else print ".TP"
            put(kind == 2 ? "\\fB" esc(tag) "\\fR" : fmt(tag, 1))
            itembody(m + 1, e, txt)
            m = e + 1
        }
        if (compact) print ".PD"
        return m
    }
    # the text of an item: lines a..b after its tag line, txt the text on the tag line
    function itembody(a, b, txt,   i, j, k) {
        i = a
        while (1) {
            for (j = i; j <= b && !nested(j, b); j++) ;
            text(i, j - 1, txt); txt = ""
            if (j > b) return
            k = ind(L[j])
            print ".RS"
            i = list(j, k, b, 1)
            print ".RE"
            if (i <= b) print ".IP"
        }
    }

    # the usage block: lines a..b, "usage: " dropped and the rest dedented with it. A line too
    # long for the page is broken before its last top-level [..], (..), option or "| ALT" that fits
    # (inside one (..) group when there is none outside; after the first one when none fits), and
    # what is left runs on into the next line of the same form.
    function usage(a, b,   i, s, k, c, cmd, cont, lead, carry, ccont) {
        print ".PP"; print ".nf"
        lead = L[a]; sub(/^usage: */, "", lead); match(lead, /^[^ ]+/); lead = substr(lead, 1, RLENGTH)
        carry = ""
        for (i = a; i <= b; i++) {
            s = L[i]
            if (i == a) sub(/^usage: */, "", s)
            else if (ind(s) >= 7) s = substr(s, 8)
            else s = trim(s)
            sub(/ +$/, "", s); k = ind(s); c = substr(s, k + 1); cmd = ""
            if (substr(c, 1, length(lead) + 1) == lead " " && match(c, /^[a-z]+ ([a-z]+ )?/)) {
                if (carry != "") wrap(spaces(ccont) carry, "", ccont, 1)
                cmd = substr(c, 1, RLENGTH - 1); cont = k + RLENGTH
            } else {
                cont = k
                if (carry != "") s = spaces(k) carry " " c
            }
            carry = wrap(s, cmd, cont, 0); ccont = cont
        }
        if (carry != "") wrap(spaces(ccont) carry, "", ccont, 1)
        print ".fi"
    }
    # where to break usage line s (continuation indent cont): the position of the space, or 0
    function brk(s, cont,   x, c, d, lvl, br, over) {
        for (lvl = 0; lvl <= 1; lvl++) {
            d = 0; br = 0; over = 0
            for (x = 1; x < length(s) && !over; x++) {
                c = substr(s, x, 1)
                if (c == "[" || c == "(") d++
                else if (c == "]" || c == ")") { if (d > 0) d-- }
                else if (c == " " && d == lvl && x > cont + 1 && (index("[(|", substr(s, x + 1, 1)) ||
                         substr(s, x + 1, 1) == "-" && substr(s, x - 1, 1) != "|"))
                    if (x <= W + 1) br = x; else if (!br) over = x
            }
            if (br) return br
            if (over && lvl == 0) return over
        }
        return over
    }
    # print usage line s (cmd: the command words it starts with, or ""), broken where too long;
    # unless final, stop after the first break and return what is left
    function wrap(s, cmd, cont, final,   br) {
        while (length(s) > W && (br = brk(s, cont))) {
            uline(substr(s, 1, br - 1), cmd); cmd = ""
            s = substr(s, br + 1); sub(/^ +/, "", s)
            if (!final) return s
            s = spaces(cont) s
        }
        uline(s, cmd)
        return ""
    }
    function uline(s, cmd,   k) {
        sub(/ +$/, "", s)
        if (cmd == "") { put(fmt(s, 2)); return }
        k = ind(s)
        put(spaces(k) "\\fB" esc(cmd) "\\fR" fmt(substr(s, k + length(cmd) + 1), 2))
    }

    END {
        i = 1; gap = 0
        while (i <= n) {
            s = L[i]; k = ind(s)
            if (blank(s)) { gap = 1; i++; continue }
            if (s ~ /^usage:/) {
                for (j = i + 1; j <= n && !blank(L[j]) && ind(L[j]) > 0; j++) ;
                usage(i, j - 1); i = j; last = "usage"
            } else if (k == 0 && heading(s)) {
                s = substr(s, 1, length(s) - 1)
                s = toupper(substr(s, 1, 1)) substr(s, 2)
                t = esc(s); gsub(/"/, "\\(dq", t)
                print ".SS \"" t "\""; i++; last = "heading"
            } else if (k > 0 && item(i)) {
                i = list(i, k, n, 0); last = "list"
            } else if (k == 0) {
                for (j = i + 1; j <= n && !blank(L[j]) && ind(L[j]) == 0 && L[j] !~ /^usage:/ &&
                                !heading(L[j]); j++) ;
                print ".PP"; text(i, j - 1, ""); i = j; last = "prose"
            } else {
                cols = 0
                for (j = i; j <= n && !blank(L[j]) && ind(L[j]) > 0 && !item(j); j++)
                    if (trim(L[j]) ~ /[^ ]   *[^ ]/) cols = 1
                if (gap || last != "prose") print ".PP"
                print ".RS 4n"
                if (cols) {
                    print ".nf"
                    for (; i < j; i++) put(fmt(substr(L[i], 3), 0))
                    print ".fi"
                } else text(i, j - 1, "")
                print ".RE"
                i = j; last = "block"
            }
            gap = 0
        }
    }'
}

cat <<EOF
.\\" cvr.1 - generated by tools/man.sh from 'cvr --help' and 'cvr help COMMAND'; do not edit
.TH CVR 1 "$DATE" "cvr $VERSION" "User Commands"
.SH NAME
cvr \\- direct volume rendering of curvilinear grids on an emulated SGI VGX pipeline
.SH SYNOPSIS
EOF
printf '%s\n' "$help" | sed '/^$/q' | conv
echo ".SH DESCRIPTION"
printf '%s\n' "$help" | sed '1,/^$/d' | conv
for c in $commands; do
    text=$("$CVR" help "$c")
    echo ".SH \"CVR $(echo "$c" | tr a-z A-Z)\""
    printf '%s\n' "$text" | conv
done
cat <<'EOF'
.SH EXIT STATUS
0 on success; 1 when the thing checked fails (for example \fBcvr diff\fR over its threshold);
2 for a usage or input error.
.SH ENVIRONMENT
.TP
.B CVR_DATA
where the NASA PLOT3D files are looked for (the demo and tests; default ../shared/data).
.SH SEE ALSO
Van Gelder, A. and Wilhelms, J.,
\fIRapid Exploration of Curvilinear Grids Using Direct Volume Rendering\fR,
UCSC\-CRL\-93\-02, 1993.
EOF
