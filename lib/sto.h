/*
 * sto.h - OpenSim storage files (prefix sto_): the .sto / .mot text format
 * that OpenSim's Storage and STOFileAdapter read.
 *
 *   <name>
 *   version=1
 *   nRows=<rows>
 *   nColumns=<1 + columns>
 *   inDegrees=yes|no
 *   <comment lines>
 *   endheader
 *   time<TAB><label>...
 *   <t><TAB><value>...
 *
 * OpenSim reads every header line holding '=' as "key=value" metadata, so
 * comment lines must not contain '=' (sto_write refuses them).  Values are
 * written in the shortest form that reads back exactly (txt_num).
 */
#ifndef BF_STO_H
#define BF_STO_H

#include <stdio.h>

#include "bf.h"
#include "table.h"

/* Write the table t (time column first, then its columns in order) as a
 * storage file named `name` (the first header line).  scale multiplies
 * every value column (180/pi turns radians into the degrees that
 * in_degrees = 1 announces); the time column is written as is.  Column
 * labels must be free of tabs, spaces and line breaks.  Returns 0,
 * BF_EX_SOFTWARE (a comment with '=' or a line break, a bad label) or
 * BF_EX_IOERR naming `what`. */
int sto_write(FILE *f, const char *name, const tbl *t, double scale,
              int in_degrees, const char *const *comments, size_t n_comments,
              const char *what, bf_err *e);

#endif
