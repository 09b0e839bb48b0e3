/*
 * The drive assembled from its components, by concept (an umbrella: including it is
 * including them all, so a file may include only the ones it uses):
 *   circuit/layout.h       the state vector and indicators: limits, chamber roles, pneu_layout
 *   circuit/modes.h        the discrete state (pneu_modes)
 *   circuit/eval.h         what (t, y) gives once: pneu_eval, pneu_opening
 *   circuit/spools.h       the circuit level's spools
 *   circuit/drive.h        the circuit itself (pneu_circuit) and its functions of (t, y)
 *   circuit/propvalve.h    the proportional Р2 (propvalve.c)
 *   circuit/valvetiming.h  the on/off valves' delay and lag (valvetiming.c)
 *   circuit/line.h         pneumatic lines (line.c)
 */
#ifndef PNEU_CIRCUIT_H
#define PNEU_CIRCUIT_H

#include "circuit/drive.h"
#include "circuit/eval.h"
#include "circuit/layout.h"
#include "circuit/line.h"
#include "circuit/modes.h"
#include "circuit/propvalve.h"
#include "circuit/spools.h"
#include "circuit/valvetiming.h"

#endif
