/*
 * Inverse dynamics and gravity torque of the paper arm, computed with the generated C model.
 *
 * Build against the checked-in model (or any `derive --out DIR` folder):
 *   cc -std=c99 -I../../generated/paper_arm main.c ../../generated/paper_arm/paper_arm_model.c -lm
 * Add -DPAPER_ARM_USE_FLOAT for single precision (both files must see the same define).
 */
#include <stdio.h>

#include "paper_arm_model.h"

/* One line "name: v0 v1 ...", every digit of the value (the cast only widens a float). */
static void print_vector(const char *name, const paper_arm_real *v, int size)
{
    int i;
    printf("%s:", name);
    for (i = 0; i < size; ++i) {
        printf(" %.17g", (double)v[i]);
    }
    printf("\n");
}

int main(void)
{
    /* The state: values exactly representable in float, so the same source builds warning-free
       in both precisions under -Wconversion. */
    const paper_arm_real q[PAPER_ARM_DOF] = {0.5, -0.75};     /* rad */
    const paper_arm_real dq[PAPER_ARM_DOF] = {1.25, -0.5};    /* rad/s */
    const paper_arm_real ddq[PAPER_ARM_DOF] = {2.0, 0.25};    /* rad/s^2 */

    /* Outputs are caller-owned; the generated functions only write into them. */
    paper_arm_real tau[PAPER_ARM_INVERSE_DYNAMICS_OUT_SIZE];
    paper_arm_real gravity[PAPER_ARM_GRAVITY_TORQUE_OUT_SIZE];

    paper_arm_inverse_dynamics(q, dq, ddq, tau);
    paper_arm_gravity_torque(q, gravity);

    print_vector("q", q, PAPER_ARM_DOF);
    print_vector("dq", dq, PAPER_ARM_DOF);
    print_vector("ddq", ddq, PAPER_ARM_DOF);
    print_vector("tau", tau, PAPER_ARM_INVERSE_DYNAMICS_OUT_SIZE);
    print_vector("gravity", gravity, PAPER_ARM_GRAVITY_TORQUE_OUT_SIZE);
    return 0;
}
