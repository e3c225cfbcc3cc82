"""The IEEE 1855 vocabulary the FML writer and reader share: namespaces, variables, sides."""

from __future__ import annotations

#: The namespace of IEEE 1855-2016 documents.
IEEE1855 = "http://www.ieee1855.org"
#: The namespace of our extension element (gains, K, type reducer).
EXTENSION = "urn:it2rrr"
_VARIABLES = (("e", "error", "input"), ("de", "error_rate", "input"), ("u", "output", "output"))
_SCALES = {
    "e": "K_p (theta_measured - theta_desired), dimensionless",
    "de": "K_d d/dt (theta_measured - theta_desired), dimensionless",
    "u": "torque / K_o, dimensionless",
}
_KM = "custom_karnikmendel"
#: The attributes of our extension element, in their order, for the values of
#: :func:`fuzzy.interchange.extension_values`.
_EXTENSION = dict(n_points="points", K_p="k_p", K_d="k_d", K_o="k_o", type_reducer="typeReducer")
_EXTENSION.update(max_iterations="maxIterations")
_SIDES = ("upper", "lower")


def _q(tag: str) -> str:
    return f"{{{IEEE1855}}}{tag}"
