/* A minimal SVG writer for the host plots: rectangles, lines, polylines and text on a canvas. */
#ifndef SIMSVG_H
#define SIMSVG_H

#include <stdbool.h>
#include <stdio.h>

typedef struct svg {
    FILE *out;
    bool failed; /* set once any write fails; svg_close reports it */
} svg_t;

/* Opens path for writing and emits the SVG header for a width x height canvas (pixels).
 * Returns false (errno set) when the file cannot be created. */
bool svg_open(svg_t *s, const char *path, double width, double height);

/* Starts an SVG document on an already open stream (not closed by svg_close). */
void svg_begin(svg_t *s, FILE *out, double width, double height);

/* Filled rectangle; fill and stroke are SVG colours ("none" allowed). */
void svg_rect(svg_t *s, double x, double y, double w, double h, const char *fill,
              const char *stroke);

/* Straight line with a stroke width; dashed when dash is true. */
void svg_line(svg_t *s, double x1, double y1, double x2, double y2, const char *stroke,
              double width, bool dash);

/* Polyline through n points (xs[i], ys[i]); non-finite points split the line. */
void svg_polyline(svg_t *s, const double *xs, const double *ys, int n, const char *stroke,
                  double width);

/* Text at (x, y); anchor is "start", "middle" or "end"; the text is XML-escaped. */
void svg_text(svg_t *s, double x, double y, double size, const char *anchor, const char *fill,
              const char *text);

/* Small filled circle (a marker). */
void svg_circle(svg_t *s, double cx, double cy, double r, const char *fill);

/* Ends the document and closes the file when svg_open opened it. Returns false when any
 * write failed. */
bool svg_close(svg_t *s);

#endif
