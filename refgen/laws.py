"""Closed-form hydraulic laws of the reference generator, written from the physics.

The only place that follows hydronet on purpose is the regularised orifice law (laminar core
near zero flow), so that the no-effect baseline of the generator and hydronet's simulation
of networks/dyno_strut.yaml agree: a turbulent opening of effective area Cd*a passes

    q = Cd a sqrt(2/rho) dp / (dp^2 + dp_cr^2)^(1/4)

with dp_cr = rho/2 (Re_cr nu / (D Cd))^2 (D the hydraulic diameter of the opening, Re_cr 12
for an orifice; for a loss-factor part Cd a = A/sqrt(K), dp_cr = K rho/2 (Re_cr nu / D)^2 with
Re_cr 100 on the bore). The drop at a given flow is the exact inverse of that law, derived
here: with r = q^2 / (Cd a)^2 rho/2, dp^2 = r (r + sqrt(r^2 + 4 dp_cr^2)) / 2.
"""
import math

G0 = 9.80665


class Opening:
    """A turbulent opening with a laminar core (orifice, fitting, elbow)."""

    def __init__(self, cda, dp_cr, rho):
        self.cda = cda
        self.dp_cr = dp_cr
        self.rho = rho
        self.c = cda * math.sqrt(2.0 / rho)

    @staticmethod
    def orifice(area, rho, nu, cd=0.65, re_cr=12.0):
        d_h = math.sqrt(4.0 * area / math.pi)
        v_cr = re_cr * nu / d_h
        return Opening(cd * area, 0.5 * rho * (v_cr / cd) ** 2, rho)

    @staticmethod
    def loss_factor(bore, k, rho, nu, re_cr=100.0):
        area = math.pi * bore * bore / 4.0
        v_cr = re_cr * nu / bore
        return Opening(area / math.sqrt(k), max(0.5 * k * rho * v_cr * v_cr, 1e-9), rho)

    def flow(self, dp):
        return self.c * dp / (dp * dp + self.dp_cr * self.dp_cr) ** 0.25

    def drop(self, q):
        """Pressure drop at flow q: the inverse of `flow`, in closed form."""
        r = 0.5 * self.rho * q * q / (self.cda * self.cda)
        dp2 = 0.5 * r * (r + math.sqrt(r * r + 4.0 * self.dp_cr * self.dp_cr))
        return math.copysign(math.sqrt(dp2), q)
