//! The log categories every FMU declares (in its modelDescription.xml) and logs under; shared
//! by the FMI layer and the XML generator, so neither imports the other.

/// Log categories declared in the XML.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logEvents",
        "Initialisation, steps, resets, state save and restore",
    ),
    ("logStatusWarning", "Warnings"),
    ("logStatusError", "Errors (always logged)"),
    ("logCalls", "Every FMI call"),
];
