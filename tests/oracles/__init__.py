"""Readable numpy versions of the C kernel's per-tick laws, the oracles the kernel is tested against.

The climbing controller runs each law once, in ``src/wallclimb/control/_hotpath.c``. These modules
write the same laws out in numpy and MuJoCo calls (``mj_jac``, ``mj_applyFT``, ``mj_jacSubtreeCom``,
``mj_objectVelocity``, ``mju_subQuat``); the tests check them against MuJoCo's own quantities
(``mj_rne``, ``efc_force``, finite differences, the grip split's optimality conditions) and the kernel
against them. Nothing under ``src/`` imports them.
"""
