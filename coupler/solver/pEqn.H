// Pressure equation from d(eps)/dt + div(eps u) = 0, with the eps-weighted
// face flux built from a face momentum balance (docs/solver.md, "Face flux").
//
// Per cell the momentum equation reads A u = H - epsP grad(p_rgh)/rho, so the
// superficial velocity is eps u = G (w - grad p_rgh) with the conductance
// G = eps epsP/(rho A) and the equivalent pressure gradient w = rho H/epsP of
// everything but the pressure.  Between two cell centres the resistances 1/G
// and the gradients w act in series, so the face takes their distance-weighted
// sums (reverseLinear): a harmonic mean of G.  Linear interpolation of rAU
// across a jump in Ksl (the surface of a packed bed) instead lets the open
// cell's 1/A dominate the face and drops half a bed cell of pressure.
// The transient part of H enters through the previous face flux alphaPhi0
// (Euler), so a steady state does not depend on deltaT.
{
    volScalarField rAU(1.0/UEqn.A());
    const volScalarField G("G", eps*epsP*rAU/rho);
    const surfaceScalarField Gf
    (
        "Gf",
        1.0/reverseLinear<scalar>(mesh).interpolate(1.0/G)
    );

    const volVectorField H(UEqn.H());
    const dimensionedScalar rDeltaT(1.0/runTime.deltaT());
    volVectorField w("w", rho*(H - rDeltaT*eps.oldTime()*U.oldTime())/epsP);
    forAll(w.boundaryField(), patchi)
    {
        // the next cell's value, not one built from U_b on the patch
        if (!w.boundaryField()[patchi].coupled())
        {
            w.boundaryFieldRef()[patchi] =
                w.boundaryField()[patchi].patchInternalField();
        }
    }

    surfaceScalarField alphaPhiHbyA
    (
        "alphaPhiHbyA",
        Gf
       *(
            (reverseLinear<vector>(mesh).interpolate(w) & mesh.Sf())
          + rho*rDeltaT
           *reverseLinear<scalar>(mesh).interpolate(1.0/epsP)*alphaPhi0
        )
    );

    // Non-coupled patches.  fixedFluxPressure patches keep the flux above,
    // built from the next cell's values (G, w and epsP are extrapolated), so
    // the pressure gradient set there balances that cell's momentum (drag
    // included) and the patch pressure is extrapolated: the patch-mean
    // pressure drop is second-order.  The others take eps_b HbyA_b.Sf with
    // the constrained HbyA (zero through symmetry planes, U_b through
    // fixed-value patches, the cell value through zero-gradient outlets).
    volVectorField HbyA(constrainHbyA(rAU*H, U, p_rgh));
    {
        const volScalarField::Boundary& pBf = p_rgh.boundaryField();
        surfaceScalarField::Boundary& fluxBf = alphaPhiHbyA.boundaryFieldRef();
        forAll(pBf, patchi)
        {
            if
            (
                !pBf[patchi].coupled()
             && !isA<fixedFluxPressureFvPatchScalarField>(pBf[patchi])
            )
            {
                fluxBf[patchi] =
                    epsf.boundaryField()[patchi]
                   *(
                        HbyA.boundaryField()[patchi]
                      & mesh.Sf().boundaryField()[patchi]
                    );
            }
        }
    }

    // No adjustPhi: with eps changing in time the boundary fluxes need not
    // balance; a closed domain needs sum(d(eps)/dt V) = 0 from the particle
    // side (the particle volume is conserved), checked by solver-mass.

    // fixedFluxPressure patches get the gradient that makes the final flux
    // eps_b U_b.Sf
    constrainPressure(p_rgh, eps, U, alphaPhiHbyA, Gf);

    while (pimple.correctNonOrthogonal())
    {
        fvScalarMatrix pEqn
        (
            fvm::laplacian(Gf, p_rgh)
         ==
            fvc::ddt(eps) + fvc::div(alphaPhiHbyA)
        );

        pEqn.setReference(pRefCell, pRefValue);
        pEqn.solve(mesh.solver(p_rgh.select(pimple.finalInnerIter())));

        if (pimple.finalNonOrthogonalIter())
        {
            alphaPhi = alphaPhiHbyA - pEqn.flux();
            phi = alphaPhi/epsf;
            p_rgh.relax();

            // The cell velocity follows the face fluxes (eps u = the
            // superficial flux reconstructed), so a cell at the surface of a
            // bed carries the bed's superficial velocity, not an average
            // with its open neighbour's.
            U = fvc::reconstruct(alphaPhi)/eps;
            U.correctBoundaryConditions();
        }
    }

    // The pressure gradient the final cell momentum balance needs,
    // epsP grad(p_rgh)/rho = H - A u: consistent with the face fluxes (a bed
    // surface cell gets its own drag, not half of it), reported as gradp.
    gradpRgh = rho*(UEqn.H() - UEqn.A()*U)/epsP;
    gradpRgh.correctBoundaryConditions();
}
