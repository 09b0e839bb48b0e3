/*
 * Pneumatic lines (line.c): their cells are chambers of the network, their faces edges whose
 * flow is a state with its momentum balance; and a chamber's wetted wall area.
 */
#ifndef PNEU_CIRCUIT_LINE_H
#define PNEU_CIRCUIT_LINE_H

#include <stddef.h>

#include "circuit/drive.h"
#include "circuit/eval.h"
#include "circuit/netlist.h"
#include "pneudrive/params.h"

/* Pneumatic lines (line.c): cells are chambers of the network, faces are edges whose flow is a
 * state with its momentum balance. */
/** Add a state (name and unit live as long as the circuit); returns its index. */
int pneu_circuit_add_state(pneu_circuit *c, const char *name, const char *unit, double scale);
/** The parameter group of line component cd (line.NAME or its params), NULL if none. */
const pneu_line_params *pneu_line_params_of(const pneu_params *p, const pneu_component_def *cd);
/** 1 if line i of d runs through the cylinder's body (cylinder.ports = one_end, chamber 2). */
int pneu_line_body_channel(const pneu_params *p, const pneu_netlist_def *d, int i);
/** [m] length of line i of d, with the body's channel; its cells (0: it vanishes) and faces. */
double pneu_line_length(const pneu_params *p, const pneu_netlist_def *d, int i);
int pneu_line_segments(const pneu_params *p, const pneu_netlist_def *d, int i);
int pneu_line_faces(const pneu_params *p, const pneu_netlist_def *d, int i);
/** The node a port name stands for: itself, a line's first cell ("NAME.1", written into buf),
 * or, through a line of length 0, what that line's b is joined to; NULL for a loop of lines. */
const char *pneu_line_resolve(const pneu_params *p, const pneu_netlist_def *d, const char *name,
                              char *buf, size_t size);
/** Node id of a port name (pneu_line_resolve), -1 if none. */
int pneu_line_port_node(const pneu_circuit *c, const char *name);
/** Allocate the states of the lines of c->p.netlist (after the chambers' pressures). */
void pneu_line_states(pneu_circuit *c);
/** Add the lines' cells (chambers) to the network, in the order of pneu_line_states. */
void pneu_line_add_cells(pneu_circuit *c);
/** Add the lines' faces (edges), after every other edge; needs the nodes. */
void pneu_line_add_faces(pneu_circuit *c);
/** The derivatives of the faces' flows: momentum balances, eqs. in line.c. */
void pneu_line_rhs(const pneu_circuit *c, const double *y, const pneu_eval *e, double *ydot);
/** Rows of the faces' flows in the Jacobian J (row-major, n states). */
void pneu_line_jacobian(const pneu_circuit *c, const double *y, const pneu_eval *e, double *J,
                        int n);
/** [m²] wetted wall area of chamber ch at its volume W [m³] (the right-hand side's, already
 * evaluated), for the heat exchange of the energy model. */
double pneu_net_wall_area(const pneu_chamber_def *ch, double W);

#endif
