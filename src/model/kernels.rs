//! Which vector width the hot loops run at: the step's matrix–vector product, its bound check,
//! the sprung rows the accelerations need and the matrix exponential's products, compiled
//! three times (baseline x86-64, AVX2, AVX-512) and chosen once per process from the CPU's
//! features. Every path sums each element's terms in the same order without fused
//! multiply–add, so all give the same bits: a saved state continues identically on another CPU.
//! `VEHICLECARGO_KERNEL=baseline|avx2|avx512` forces one (tests compare them); other targets
//! than x86-64 have the baseline alone.

use std::sync::OnceLock;

/// The environment variable that forces a path.
pub const FORCE: &str = "VEHICLECARGO_KERNEL";

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Width {
    Baseline,
    Avx2,
    Avx512,
}

const WIDTHS: [(Width, &str); 3] = [(Width::Baseline, "baseline"), (Width::Avx2, "avx2"), (Width::Avx512, "avx512")];

/// A kernel path this CPU can run: only [`Kernel::named`] makes one, after checking the CPU,
/// so holding one is what makes calling its `target_feature` code sound.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Kernel(Width);

impl Kernel {
    /// The path of that name (baseline, avx2, avx512) if this CPU has its features.
    pub fn named(name: &str) -> Option<Kernel> {
        let &(width, _) = WIDTHS.iter().find(|(_, n)| *n == name)?;
        available(width).then_some(Kernel(width))
    }

    #[cfg(target_arch = "x86_64")]
    pub(crate) fn width(self) -> Width {
        self.0
    }

    pub fn name(self) -> &'static str {
        WIDTHS.iter().find(|(w, _)| *w == self.0).map_or("baseline", |(_, n)| n)
    }

    /// Every path this CPU can run, the baseline first.
    pub fn available() -> Vec<Kernel> {
        WIDTHS.iter().filter_map(|(_, name)| Kernel::named(name)).collect()
    }

    /// The widest path this CPU has.
    fn widest() -> Kernel {
        *Kernel::available().last().unwrap_or(&Kernel(Width::Baseline))
    }
}

#[cfg(target_arch = "x86_64")]
fn available(width: Width) -> bool {
    match width {
        Width::Baseline => true,
        Width::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
        Width::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn available(width: Width) -> bool {
    width == Width::Baseline
}

/// The path of this process and, when `VEHICLECARGO_KERNEL` asked for one it cannot have,
/// why not.
fn choice() -> &'static (Kernel, Option<String>) {
    static CHOICE: OnceLock<(Kernel, Option<String>)> = OnceLock::new();
    CHOICE.get_or_init(|| choose(std::env::var(FORCE).ok().as_deref()))
}

fn choose(forced: Option<&str>) -> (Kernel, Option<String>) {
    let widest = Kernel::widest();
    let Some(name) = forced else { return (widest, None) };
    if let Some(kernel) = Kernel::named(name) {
        return (kernel, None);
    }
    let why = match WIDTHS.iter().any(|(_, n)| *n == name) {
        true => "this CPU lacks its instructions",
        false => "it is none of baseline, avx2, avx512",
    };
    (widest, Some(format!("{FORCE} = {name:?} cannot be used ({why}): the {} kernels run", widest.name())))
}

/// The path this process runs.
pub fn current() -> Kernel {
    choice().0
}

/// Why `VEHICLECARGO_KERNEL` was not followed, when it was set to a path this CPU cannot run.
pub fn complaint() -> Option<&'static str> {
    choice().1.as_deref()
}

/// `pub fn name(kernel: Kernel, args…)`: calls the baseline body, or the AVX2 or AVX-512 one
/// (each an `inline(always)` body instantiated inside a `target_feature` wrapper, where the
/// compiler vectorizes it at that width).
macro_rules! dispatch {
    ($(#[$doc:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),*) $(-> $ret:ty)?
        { baseline: $baseline:expr, avx2: $avx2:expr, avx512: $avx512:expr $(,)? }) => {
        $(#[$doc])*
        $vis fn $name(kernel: $crate::model::kernels::Kernel, $($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                fn avx2($($arg: $ty),*) $(-> $ret)? {
                    $avx2($($arg),*)
                }
                #[target_feature(enable = "avx512f")]
                fn avx512($($arg: $ty),*) $(-> $ret)? {
                    $avx512($($arg),*)
                }
                use $crate::model::kernels::Width;
                match kernel.width() {
                    // SAFETY: a Kernel is made only for a path whose features the CPU has.
                    Width::Avx2 => return unsafe { avx2($($arg),*) },
                    Width::Avx512 => return unsafe { avx512($($arg),*) },
                    Width::Baseline => {}
                }
            }
            let _ = kernel;
            $baseline($($arg),*)
        }
    };
}
pub(crate) use dispatch;

#[cfg(test)]
mod tests;
