//! The analytical 7-DOF linear vehicle model of Polach, Hajžman, Soukup and Volek
//! (2009), solved by Laplace transform, polynomial determinants, partial fractions
//! and convolution integrals.
