/* SVG output. Numbers are printed with a fixed precision so that the same plot gives the same
 * bytes on every run. */
#include "simsvg.h"

#include <math.h>

static bool svg_owns_stream(const svg_t *s)
{
    return s->out != stdout && s->out != stderr;
}

static void svg_check(svg_t *s, int rc)
{
    if (rc < 0) {
        s->failed = true;
    }
}

void svg_begin(svg_t *s, FILE *out, double width, double height)
{
    s->out = out;
    s->failed = false;
    svg_check(s, fprintf(out,
                         "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                         "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" "
                         "height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
                         "font-family=\"Helvetica, Arial, sans-serif\">\n"
                         "<rect x=\"0\" y=\"0\" width=\"%.0f\" height=\"%.0f\" fill=\"white\"/>\n",
                         width, height, width, height, width, height));
}

bool svg_open(svg_t *s, const char *path, double width, double height)
{
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        return false;
    }
    svg_begin(s, f, width, height);
    return true;
}

void svg_rect(svg_t *s, double x, double y, double w, double h, const char *fill,
              const char *stroke)
{
    svg_check(s, fprintf(s->out,
                         "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" "
                         "fill=\"%s\" stroke=\"%s\"/>\n",
                         x, y, w, h, fill, stroke));
}

void svg_line(svg_t *s, double x1, double y1, double x2, double y2, const char *stroke,
              double width, bool dash)
{
    svg_check(s, fprintf(s->out,
                         "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\" "
                         "stroke-width=\"%.2f\"%s/>\n",
                         x1, y1, x2, y2, stroke, width, dash ? " stroke-dasharray=\"4 3\"" : ""));
}

void svg_polyline(svg_t *s, const double *xs, const double *ys, int n, const char *stroke,
                  double width)
{
    bool open = false;
    for (int i = 0; i < n; i++) {
        bool ok = isfinite(xs[i]) && isfinite(ys[i]);
        if (ok && !open) {
            svg_check(s, fprintf(s->out,
                                 "<polyline fill=\"none\" stroke=\"%s\" "
                                 "stroke-width=\"%.2f\" points=\"",
                                 stroke, width));
            open = true;
        }
        if (ok) {
            svg_check(s, fprintf(s->out, "%.2f,%.2f ", xs[i], ys[i]));
        } else if (open) {
            svg_check(s, fprintf(s->out, "\"/>\n"));
            open = false;
        }
    }
    if (open) {
        svg_check(s, fprintf(s->out, "\"/>\n"));
    }
}

void svg_text(svg_t *s, double x, double y, double size, const char *anchor, const char *fill,
              const char *text)
{
    svg_check(s, fprintf(s->out,
                         "<text x=\"%.2f\" y=\"%.2f\" font-size=\"%.1f\" text-anchor=\"%s\" "
                         "fill=\"%s\">",
                         x, y, size, anchor, fill));
    for (const char *p = text; *p != '\0'; p++) {
        int rc;
        switch (*p) {
        case '<':
            rc = fputs("&lt;", s->out);
            break;
        case '>':
            rc = fputs("&gt;", s->out);
            break;
        case '&':
            rc = fputs("&amp;", s->out);
            break;
        case '"':
            rc = fputs("&quot;", s->out);
            break;
        default:
            rc = fputc(*p, s->out);
            break;
        }
        svg_check(s, rc == EOF ? -1 : 0);
    }
    svg_check(s, fprintf(s->out, "</text>\n"));
}

void svg_circle(svg_t *s, double cx, double cy, double r, const char *fill)
{
    svg_check(s, fprintf(s->out, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"%s\"/>\n", cx,
                         cy, r, fill));
}

bool svg_close(svg_t *s)
{
    svg_check(s, fprintf(s->out, "</svg>\n"));
    if (svg_owns_stream(s)) {
        if (fclose(s->out) != 0) {
            s->failed = true;
        }
    } else if (fflush(s->out) != 0) {
        s->failed = true;
    }
    s->out = NULL;
    return !s->failed;
}
