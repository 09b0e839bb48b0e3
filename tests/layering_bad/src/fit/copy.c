/* A fixture for layering_detects: a circuit passed by value. */
struct pneu_circuit;
static double settle_copy(const pneu_circuit c, int n);
