// Pressure equation from d(eps)/dt + div(eps u) = 0 with
// u = HbyA - rAU*epsP*grad(p_rgh)/rho on the faces.
{
    volScalarField rAU(1.0/UEqn.A());
    surfaceScalarField rAUf("rAUf", fvc::interpolate(rAU));
    surfaceScalarField Dp("Dp", fvc::interpolate(epsP)*rAUf/rho);

    tmp<volVectorField> tHbyA(rAU*UEqn.H());

    // On fixedFluxPressure patches the boundary flux of the unconstrained
    // HbyA (cell values) makes the pressure gradient there balance the
    // momentum equation of the next cell (drag, ...): the patch pressure is
    // then extrapolated, not the cell value, and the patch-mean pressure
    // drop is second-order.  The final flux still equals U_b & Sf.
    const volScalarField::Boundary& pBf = p_rgh.boundaryField();
    PtrList<scalarField> rawFlux(pBf.size());
    forAll(pBf, patchi)
    {
        if (isA<fixedFluxPressureFvPatchScalarField>(pBf[patchi]))
        {
            rawFlux.set
            (
                patchi,
                new scalarField
                (
                    tHbyA().boundaryField()[patchi]
                  & mesh.Sf().boundaryField()[patchi]
                )
            );
        }
    }

    volVectorField HbyA(constrainHbyA(tHbyA, U, p_rgh));
    surfaceScalarField phiHbyA
    (
        "phiHbyA",
        fvc::flux(HbyA) + epsf*rAUf*fvc::ddtCorr(U, phi)
    );
    forAll(rawFlux, patchi)
    {
        if (rawFlux.set(patchi))
        {
            phiHbyA.boundaryFieldRef()[patchi] = rawFlux[patchi];
        }
    }

    // No adjustPhi: with eps changing in time the boundary fluxes need not
    // balance; a closed domain needs sum(d(eps)/dt V) = 0 from the particle
    // side (the particle volume is conserved), checked by solver-mass.

    // fixedFluxPressure patches get the gradient that reproduces U there
    constrainPressure(p_rgh, U, phiHbyA, Dp);

    while (pimple.correctNonOrthogonal())
    {
        fvScalarMatrix pEqn
        (
            fvm::laplacian(epsf*Dp, p_rgh)
         ==
            fvc::ddt(eps) + fvc::div(epsf*phiHbyA)
        );

        pEqn.setReference(pRefCell, pRefValue);
        pEqn.solve(mesh.solver(p_rgh.select(pimple.finalInnerIter())));

        if (pimple.finalNonOrthogonalIter())
        {
            phi = phiHbyA - pEqn.flux()/epsf;
            alphaPhi = epsf*phiHbyA - pEqn.flux();
            p_rgh.relax();
            U = HbyA - rAU*fvc::reconstruct(pEqn.flux()/(epsf*rAUf));
            U.correctBoundaryConditions();
        }
    }
}
