//! The functions over four states (`*_x4`, `figaroh-codegen --x4`) against the same
//! module's functions of one state: bitwise the same values at every state and entry
//! (the loop over the lanes does each state's operations in the same order; Rust never
//! fuses `a * b + c`), every entry written (the outputs are filled with NaN first).
//! Checked at the Pinocchio fixtures' states, grouped four by four, and with the group
//! rotated by one so that each state is in every lane once.

use figaroh_tests::Fixture;

macro_rules! check_x4 {
    ($name:expr, $($m:ident)::+) => {{
        use $($m)::+ as g;
        let fx = Fixture::load($name);
        let states: Vec<_> = fx.states().into_iter().map(|(q, v, a, _)| (q, v, a)).collect();
        assert!(states.len() >= g::LANES, "{}: {} states", $name, states.len());
        let (mut nz, mut b) = ([0.0; g::REGRESSOR_NNZ], [[0.0; g::N_BASE]; g::NV]);
        let mut checked = 0;
        for start in 0..states.len() {
            let pick: Vec<usize> = (0..g::LANES).map(|l| (start + l) % states.len()).collect();
            let (mut q, mut v, mut a) = ([[0.0; g::LANES]; g::NQ], [[0.0; g::LANES]; g::NV], [[0.0; g::LANES]; g::NV]);
            for (l, &s) in pick.iter().enumerate() {
                let (sq, sv, sa) = &states[s];
                for i in 0..g::NQ {
                    q[i][l] = sq[i];
                }
                for i in 0..g::NV {
                    v[i][l] = sv[i];
                    a[i][l] = sa[i];
                }
            }
            let mut nz4 = [[f64::NAN; g::LANES]; g::REGRESSOR_NNZ];
            let mut b4 = [[[f64::NAN; g::LANES]; g::N_BASE]; g::NV];
            g::regressor_nonzeros_x4(&q, &v, &a, &mut nz4);
            g::base_regressor_x4(&q, &v, &a, &mut b4);
            for (l, &s) in pick.iter().enumerate() {
                let (sq, sv, sa) = &states[s];
                let (sq, sv, sa) = (sq[..].try_into().unwrap(), sv[..].try_into().unwrap(), sa[..].try_into().unwrap());
                g::regressor_nonzeros(sq, sv, sa, &mut nz);
                g::base_regressor(sq, sv, sa, &mut b);
                for k in 0..g::REGRESSOR_NNZ {
                    assert_eq!(
                        nz4[k][l].to_bits(),
                        nz[k].to_bits(),
                        "{}: regressor_nonzeros_x4 entry {k}, lane {l} (state {s}): {} against {}",
                        $name, nz4[k][l], nz[k]
                    );
                }
                for r in 0..g::NV {
                    for c in 0..g::N_BASE {
                        assert_eq!(
                            b4[r][c][l].to_bits(),
                            b[r][c].to_bits(),
                            "{}: base_regressor_x4 ({r}, {c}), lane {l} (state {s}): {} against {}",
                            $name, b4[r][c][l], b[r][c]
                        );
                    }
                }
                checked += 1;
            }
        }
        assert_eq!(checked, states.len() * g::LANES);
    }};
}

#[test]
fn x4_functions_are_the_one_state_functions_bitwise() {
    check_x4!("ur10", figaroh_generated::ur10);
    check_x4!("staubli_tx40", figaroh_generated::staubli_tx40);
    check_x4!("panda", figaroh_generated::panda);
    check_x4!("tiago", figaroh_generated::tiago);
}
