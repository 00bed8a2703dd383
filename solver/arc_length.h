/* arc_length.h: path following past limit points for fin_newton_solve
 * (settings.arc_length); see arc_length.c.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_ARC_LENGTH_H
#define FIN_ARC_LENGTH_H

#include "newton.h"

/** Append @p record to result->steps, growing it (capacity in *@p capacity); shared
 *  by the load/time stepping of newton.c and the arc-length steps. */
int fin_newton_record_step(fin_newton_result *result, size_t *capacity, const fin_step_record *record);

/** The arc-length solve behind fin_newton_solve when settings->arc_length is set. */
int fin_arc_length_solve(fin_model *model, const fin_newton_settings *settings, fin_newton_result *result);

#endif /* FIN_ARC_LENGTH_H */
