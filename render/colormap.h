/* colormap.h: perceptually uniform colormaps (viridis, a blue-white-red diverging map).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_COLORMAP_H
#define FIN_COLORMAP_H

/** Number of entries of every colormap table. */
#define FIN_COLORMAP_SIZE 256

enum fin_colormap_id {
    FIN_COLORMAP_VIRIDIS = 0,  /**< sequential, the default */
    FIN_COLORMAP_DIVERGING = 1 /**< Moreland cool-warm, for signed fields */
};

/** The 256 sRGB entries of a colormap (entry 0 = low end). */
const unsigned char (*fin_colormap_table(enum fin_colormap_id id))[3];
/**
 * Colour at @p t in [0, 1] (clamped; NaN gives the low end), linearly
 * interpolated between table entries as the GL texture does.
 */
void fin_colormap_lookup(enum fin_colormap_id id, double t, unsigned char rgb[3]);
/** "viridis" or "diverging" (alias "coolwarm"); FIN_ERR_USAGE otherwise. */
int fin_colormap_parse(const char *name, enum fin_colormap_id *out);
/** Name of a colormap. */
const char *fin_colormap_name(enum fin_colormap_id id);

#endif /* FIN_COLORMAP_H */
