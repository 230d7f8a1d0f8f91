// Fluid momentum per unit fluid density, conservative form; the Ksl part of
// the exchange is implicit, Ksl*Us + f explicit.  The eps-weighted stress is
// eps*div(tau) (PGF) or div(tau) (FDB), tau/rho = nu*(grad U + dev2(grad U^T)).
fvVectorMatrix UEqn
(
    fvm::ddt(eps, U) + fvm::div(alphaPhi, U)
  - fvm::Sp(fvc::ddt(eps) + fvc::div(alphaPhi), U)
  - epsP()*fvm::laplacian(nu, U)
  - epsP*fvc::div(nu*dev2(T(fvc::grad(U))))
  + fvm::Sp(Ksl/rho, U)
 ==
    (Ksl*Us + f)/rho
);

UEqn.relax();

// The predictor takes the pressure gradient of the last cell balance (pEqn.H),
// not the Gauss gradient: next to the surface of a packed bed the Gauss
// gradient of the open cell holds a quarter of the bed's and would accelerate
// that cell's fluid spuriously.
if (pimple.momentumPredictor())
{
    solve(UEqn == -epsP*gradpRgh/rho);
}
