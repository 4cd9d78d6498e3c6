//! The macro behind the table of designers (at the foot of [`super`]): from one line per
//! designer (its variant, its name, its settings type) it writes the enums every other part of
//! the crate uses, and their one `match` each: the name, the serde forms, the views.
//!
//! The serialised forms are those of the hand-written enums they replace: `[designer]` is
//! internally tagged by `algorithm`, a checkpoint's state externally tagged by the name.

/// Writes [`super::AlgorithmKind`], [`super::DesignerPreset`], [`super::DesignerSettings`],
/// [`super::DesignerState`] and [`super::Designer`] from the table of designers.
macro_rules! designers {
    ($(
        $(#[cfg($cfg:meta)])?
        $(#[doc = $doc:literal])*
        $variant:ident = $name:literal ($label:literal) => $module:ident :: $settings:ident,
    )*) => {
        /// Which designer a run uses.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        pub enum AlgorithmKind {
            $(
                $(#[cfg($cfg)])?
                $(#[doc = $doc])*
                #[serde(rename = $name)]
                $variant,
            )*
        }

        impl AlgorithmKind {
            /// Every designer, in the order of the table.
            pub const ALL: &'static [AlgorithmKind] = &[$( $(#[cfg($cfg)])? AlgorithmKind::$variant, )*];

            /// The designer's name: in specs, files, reports and on the command line.
            pub fn name(self) -> &'static str {
                match self {
                    $( $(#[cfg($cfg)])? AlgorithmKind::$variant => $name, )*
                }
            }

            /// The designer's display name, in reports and figures (`ga` → "SGA").
            pub fn label(self) -> &'static str {
                match self {
                    $( $(#[cfg($cfg)])? AlgorithmKind::$variant => $label, )*
                }
            }

            /// One line on the designer (its documentation in the table).
            pub fn summary(self) -> &'static str {
                match self {
                    $( $(#[cfg($cfg)])? AlgorithmKind::$variant => concat!($($doc),*).trim(), )*
                }
            }

            /// Whether the designer is bounded by a budget of evaluations rather than by a
            /// number of generations of the run's population size.
            pub fn is_budgeted(self) -> bool {
                match self {
                    $( $(#[cfg($cfg)])? AlgorithmKind::$variant =>
                        <$module::$settings as $crate::run::designer::Design>::BUDGETED, )*
                }
            }
        }

        /// A designer's settings before its run is planned.
        #[derive(Clone, Debug, PartialEq)]
        pub enum DesignerPreset {
            $(
                $(#[cfg($cfg)])?
                $(#[doc = $doc])*
                $variant(
                    <$module::$settings as $crate::run::designer::Design>::Preset
                ),
            )*
        }

        impl DesignerPreset {
            /// The paper's settings of a designer.
            pub fn paper(kind: AlgorithmKind) -> Self {
                match kind {
                    $( $(#[cfg($cfg)])? AlgorithmKind::$variant => DesignerPreset::$variant(
                        $crate::run::designer::Preset::paper()
                    ), )*
                }
            }

            /// Which designer these settings are for.
            pub fn kind(&self) -> AlgorithmKind {
                match self {
                    $( $(#[cfg($cfg)])? DesignerPreset::$variant(_) => AlgorithmKind::$variant, )*
                }
            }

            /// The accessors of the settings a user may set.
            pub(super) fn access(&mut self) -> &mut dyn $crate::run::designer::views::PresetAccess {
                match self {
                    $( $(#[cfg($cfg)])? DesignerPreset::$variant(p) => p, )*
                }
            }

            /// Plans the run: derives every value that depends on it and checks every value.
            pub fn plan(
                self,
                budget: &$crate::run::designer::Budget<'_>,
            ) -> Result<DesignerSettings, $crate::run::designer::DesignerError> {
                Ok(match self {
                    $( $(#[cfg($cfg)])? DesignerPreset::$variant(p) => DesignerSettings::$variant(
                        $crate::run::designer::Preset::plan(p, budget)?
                    ), )*
                })
            }
        }

        /// A designer's settings planned for a run, as written in `config.toml` (`[designer]`).
        #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(tag = "algorithm")]
        pub enum DesignerSettings {
            $(
                $(#[cfg($cfg)])?
                $(#[doc = $doc])*
                #[serde(rename = $name)]
                $variant($module::$settings),
            )*
        }

        impl DesignerSettings {
            /// Which designer these settings are for.
            pub fn kind(&self) -> AlgorithmKind {
                match self {
                    $( $(#[cfg($cfg)])? DesignerSettings::$variant(_) => AlgorithmKind::$variant, )*
                }
            }

            /// The settings, whichever designer's.
            pub(super) fn view(&self) -> &dyn $crate::run::designer::views::SettingsView {
                match self {
                    $( $(#[cfg($cfg)])? DesignerSettings::$variant(s) => s, )*
                }
            }

            /// A new designer at generation 0.
            pub fn start(&self, seed: u64) -> Result<Designer, $crate::run::designer::DesignerError> {
                Ok(match self {
                    $( $(#[cfg($cfg)])? DesignerSettings::$variant(s) => Designer::$variant(
                        $crate::run::designer::views::running(s.clone(), seed)?
                    ), )*
                })
            }

            /// The designer of a checkpoint's `state` with these settings, or what does not
            /// match.
            pub fn resume(&self, state: DesignerState) -> Result<Designer, String> {
                #[allow(unreachable_patterns)]
                match (self, state) {
                    $( $(#[cfg($cfg)])? (DesignerSettings::$variant(s), DesignerState::$variant(state)) =>
                        $crate::run::designer::views::resumed(s.clone(), state)
                            .map(Designer::$variant), )*
                    (s, state) => Err(format!(
                        "holds a {} designer's state, the run's config is for {}",
                        state.kind(),
                        s.kind()
                    )),
                }
            }
        }

        /// The state of a run's designer, as serialised into every checkpoint.
        #[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
        pub enum DesignerState {
            $(
                $(#[cfg($cfg)])?
                $(#[doc = $doc])*
                #[serde(rename = $name)]
                $variant(<$module::$settings as $crate::run::designer::Design>::State),
            )*
        }

        impl DesignerState {
            /// Which designer this is.
            pub fn kind(&self) -> AlgorithmKind {
                match self {
                    $( $(#[cfg($cfg)])? DesignerState::$variant(_) => AlgorithmKind::$variant, )*
                }
            }

            /// The state, whichever designer's.
            pub fn view(&self) -> &dyn $crate::run::designer::StateView {
                match self {
                    $( $(#[cfg($cfg)])? DesignerState::$variant(s) => s, )*
                }
            }
        }

        /// A run's designer: its settings and its state. Serialised, it is its state (as
        /// [`DesignerState`]).
        #[derive(Clone, Debug)]
        pub enum Designer {
            $(
                $(#[cfg($cfg)])?
                $(#[doc = $doc])*
                $variant($crate::run::designer::Running<$module::$settings>),
            )*
        }

        impl Designer {
            /// Which designer this is.
            pub fn kind(&self) -> AlgorithmKind {
                match self {
                    $( $(#[cfg($cfg)])? Designer::$variant(_) => AlgorithmKind::$variant, )*
                }
            }

            /// The designer, whichever it is.
            pub(super) fn view(&self) -> &dyn $crate::run::designer::views::RunningView {
                match self {
                    $( $(#[cfg($cfg)])? Designer::$variant(r) => r, )*
                }
            }

            /// The designer, whichever it is, to tell.
            pub(super) fn view_mut(&mut self) -> &mut dyn $crate::run::designer::views::RunningView {
                match self {
                    $( $(#[cfg($cfg)])? Designer::$variant(r) => r, )*
                }
            }
        }

        impl serde::Serialize for Designer {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                /// The state by reference, in [`DesignerState`]'s form.
                #[derive(serde::Serialize)]
                enum StateRef<'a> {
                    $(
                        $(#[cfg($cfg)])?
                        #[serde(rename = $name)]
                        $variant(&'a <$module::$settings as $crate::run::designer::Design>::State),
                    )*
                }
                match self {
                    $( $(#[cfg($cfg)])? Designer::$variant(r) =>
                        StateRef::$variant(r.state()).serialize(serializer), )*
                }
            }
        }
    };
}
