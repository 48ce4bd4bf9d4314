// General reproduction notes (bullet items), included by paper/paper.typ.
- *Model.* The N-area model (3.10)-(3.17) is built from Table 3.1 (`data/systems/three_area.toml`).
  The tie-line term keeps the printed 2π·T#sub[ij] of (3.10); without it the inter-area modes
  change completely (tested). The ACE (3.11) uses the *published* β, because we reproduce the
  controller as published; the physics always uses D and R. The plant is advanced by the exact
  zero-order-hold discretisation with a 0.01 s step, checked against python-control's
  `forced_response` to 1e-8.
- *Table 3.1 "2H".* The model uses the printed 2H as the coefficient of sΔf (as the thesis's own
  simulations must), although the values are far below Table 2.1 unless read as 2H/f#sub[0].
- *No generation-rate constraint* in the plant: the thesis calls its MPC "nonlinear discrete" but
  Sec. 3.5 and Fig. 3.7 describe the linear model; `simulate(..., generation_rate_limit=...)` offers one.
- *MPC augmentation.* The printed augmented model (4.6)-(4.7), state [x(k); u(k−1)], has no
  integral action against an unmeasured load step: the ACE keeps an offset. We use the velocity
  form of the same reference (state [Δx(k); y(k)]), which is offset-free; the printed form is
  available as `augmentation="input"`.
- *Random load.* "White noise with a maximum of 0.1 pu" is read as independent uniform draws on
  [−max, +max] per area, held for 0.1 s (one controller sample), seeded; every noisy case runs over
  20 seeds and is reported with a 95 % t-interval.

*Errata found in the thesis* (those in the published tables are encoded in tests that fail if
the erratum disappears; the chapter notes below add the ones found while reproducing each
chapter):

- *Table 3.1:* β ≠ D + 1/R in areas 2 and 3 (0.3827 vs 0.3823; 0.3692 vs 0.3696).
- *Tables 3.3 and 3.5:* the printed Cp equal 2/(6σ), not (USL − LSL)/(6σ) with the printed
  USL/LSL = ±0.5 (which would give 0.94, 0.85, 0.93 for PI and 0.79, 0.56, 0.86 for MPC, all below 1);
  the prose "USL − LSL about 2 Hz" contradicts the printed limits, and "5 % of 50 Hz is about 1 Hz"
  is wrong (it is 2.5 Hz).
- *Eq. (3.31) vs the tables:* (3.31) defines POR = 1st peak / setpoint, the tables use 1 + F#sub[B]/F#sub[A].
- *Table 4.5:* three "avg" cells differ from the mean of the printed areas in the last digit
  (rounding level, probably not an error).
- *Eq. (2.14):* the input matrix puts both inputs in the wrong rows (with it, raising ΔP#sub[c] would
  lower the frequency); (2.11)-(2.13) are right. The labels of (2.12) (governor) and (2.13)
  (turbine) are swapped.
- *Eq. (2.28):* tan δ where sin δ belongs on the right-hand side; (2.30)-(2.34) are right.
- *Eq. (2.20):* ω#sub[0] = 377 rad/s is a 60 Hz base in a thesis that otherwise uses 50 Hz; the model
  called "excitation" has no excitation dynamics.
- *Eqs. (3.26)-(3.28):* Δ written on the full P#sub[m] and P#sub[max]; (3.28) drops the ΔP#sub[m] input.
- *Eq. (4.14) and L(0):* the printed initial condition √(2p)[1 … 1]#super[T] is the
  continuous-time one; the discrete network needs L(0) = √β[1, −a, a#super[2], …]#super[T]
  with β = 1 − a#super[2], and the last row of A#sub[l] has sign errors.
- *Eq. (4.32):* continuous-time coefficients (−1/T, K/T) written into a discrete recursion; the
  discrete form is A = e#super[−T#sub[s]/T], B = K(1 − e#super[−T#sub[s]/T]). (4.39)-(4.42) use ñ both
  for the number of samples and for the input dimension.
- *Labels:* Table 3.3 repeats Table 3.2's title; the prose cites the source papers' numbering
  ("table IV", "equations (1), (3) and (4)"); Sec. 4.5.1b says "In this case I" for case II.
- *Table 3.4:* the MPC settling time is shorter than its rise and peak times in areas 1 and 3
  (Ts 0.675 < Tr 1.039; Ts 0.604 < Tr 0.962), which no definition of Ts allows.
- *Sec. 4.5.2 against its own tables:* "smaller overshoot than [27]" fails for the prime mover of
  Table 4.4 case I (0.3080, 0.3473, 0.4318 against 0.1465, 0.1729, 0.1652), and "higher σ" fails in
  area 2 (0.0354 < 0.0443); "smaller IAE and ITAE but higher ISE" fails for IAE in area 2
  (1.6532 > 1.6508; 1.6792 > 1.6748) and for ISE in area 3 (0.6589 < 0.6593; 0.7626 < 0.7685).
- *Sec. 4.5.2:* a = 0.1 is chosen "to ensure the MPC stability", while Sec. 4.5.1 and chapter 3
  use a = 0.3 on the same plant (our verdict on the claim is in the claims table).
- *Fig. 4.3:* the caption reads "Fig. 4.3 Fig. 1.MPC controller responses in case I".
