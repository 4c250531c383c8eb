//! `modelDescription.xml` of FMI 2.0 and FMI 3.0, read with roxmltree: what shipland
//! needs of it, every element and attribute it does not know passed over (the
//! standard lets tools add their own). Errors name the line.

use std::collections::BTreeMap;

/// Which standard an FMU follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FmiVersion {
    V2,
    V3,
}

impl std::fmt::Display for FmiVersion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FmiVersion::V2 => "FMI 2.0",
            FmiVersion::V3 => "FMI 3.0",
        })
    }
}

/// The `<CoSimulation>` element.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub can_get_and_set_state: bool,
    pub can_serialize_state: bool,
    pub can_handle_variable_step: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub needs_execution_tool: bool,
}

/// A unit of `<UnitDefinitions>`: exponents of kg, m, s, A, K, mol, cd, rad (the
/// order of [`shipland_framework::unit::BASE`]), factor and offset.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitDefinition {
    pub name: String,
    pub base: [i8; 8],
    pub factor: f64,
    pub offset: f64,
    pub line: u32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    StructuralParameter,
    Input,
    Output,
    Local,
    Independent,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// A variable's type, in the FMI 3.0 names (FMI 2.0's `Real` is `Float64`, its
/// `Integer` `Int32`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Float64,
    Float32,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
    Enumeration,
    Clock,
}

impl VarType {
    pub fn is_float(self) -> bool {
        matches!(self, VarType::Float64 | VarType::Float32)
    }

    pub fn is_integer(self) -> bool {
        matches!(
            self,
            VarType::Int8
                | VarType::UInt8
                | VarType::Int16
                | VarType::UInt16
                | VarType::Int32
                | VarType::UInt32
                | VarType::Int64
                | VarType::UInt64
                | VarType::Enumeration
        )
    }

    /// The element name in `modelDescription.xml` of this version.
    pub fn xml_name(self, v: FmiVersion) -> &'static str {
        match (v, self) {
            (FmiVersion::V2, VarType::Float64) => "Real",
            (FmiVersion::V2, VarType::Int32) => "Integer",
            (_, VarType::Float64) => "Float64",
            (_, VarType::Float32) => "Float32",
            (_, VarType::Int8) => "Int8",
            (_, VarType::UInt8) => "UInt8",
            (_, VarType::Int16) => "Int16",
            (_, VarType::UInt16) => "UInt16",
            (_, VarType::Int32) => "Int32",
            (_, VarType::UInt32) => "UInt32",
            (_, VarType::Int64) => "Int64",
            (_, VarType::UInt64) => "UInt64",
            (_, VarType::Boolean) => "Boolean",
            (_, VarType::String) => "String",
            (_, VarType::Binary) => "Binary",
            (_, VarType::Enumeration) => "Enumeration",
            (_, VarType::Clock) => "Clock",
        }
    }
}

/// One variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub description: String,
    pub causality: Causality,
    pub variability: Variability,
    pub ty: VarType,
    /// The start value(s), as written (several, space-separated, for an array).
    pub start: Option<String>,
    /// The unit's name (its own, or its declared type's).
    pub unit: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// FMI 3.0 array dimensions (each fixed by `start`); empty for a scalar.
    pub dims: Vec<usize>,
    /// A dimension given by a structural parameter: not supported (named for the message).
    pub variable_dims: Option<String>,
    /// What shipland wrote about the variable when it exported the FMU
    /// (`<Annotation type="org.shipland">`/`<Tool name="org.shipland">`): the port's
    /// type (`Vec3`), for a faithful import.
    pub shipland_type: Option<String>,
    pub line: u32,
}

impl Variable {
    /// How many scalars it holds.
    pub fn len(&self) -> usize {
        self.dims.iter().product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// What shipland needs of a model description.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelDescription {
    pub version: FmiVersion,
    /// As written, e.g. `2.0` or `3.0`.
    pub fmi_version: String,
    pub model_name: String,
    pub description: String,
    /// FMI 2.0 `guid`, FMI 3.0 `instantiationToken`.
    pub token: String,
    pub co_simulation: Option<CoSimulation>,
    pub has_model_exchange: bool,
    pub default_step: Option<f64>,
    pub units: BTreeMap<String, UnitDefinition>,
    pub variables: Vec<Variable>,
}

/// A problem with the XML, at a line (0 when the whole file is at fault).
#[derive(Clone, Debug, PartialEq)]
pub struct MdError {
    pub line: u32,
    pub message: String,
}

impl std::fmt::Display for MdError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.line > 0 {
            write!(f, "modelDescription.xml:{}: {}", self.line, self.message)
        } else {
            write!(f, "modelDescription.xml: {}", self.message)
        }
    }
}

fn err(line: u32, message: impl Into<String>) -> MdError {
    MdError {
        line,
        message: message.into(),
    }
}

fn line_of(doc: &roxmltree::Document, n: roxmltree::Node) -> u32 {
    doc.text_pos_at(n.range().start).row
}

fn parse_bool(doc: &roxmltree::Document, n: roxmltree::Node, attr: &str) -> Result<bool, MdError> {
    match n.attribute(attr) {
        None => Ok(false),
        Some("true") | Some("1") => Ok(true),
        Some("false") | Some("0") => Ok(false),
        Some(other) => Err(err(
            line_of(doc, n),
            format!("attribute {attr}=\"{other}\" is not a boolean (true or false)"),
        )),
    }
}

fn parse_f64(doc: &roxmltree::Document, n: roxmltree::Node, attr: &str) -> Result<Option<f64>, MdError> {
    n.attribute(attr)
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .map_err(|_| err(line_of(doc, n), format!("attribute {attr}=\"{t}\" is not a number")))
        })
        .transpose()
}

/// Reads a model description. `xml` is the file's text.
pub fn parse(xml: &str) -> Result<ModelDescription, MdError> {
    let opts = roxmltree::ParsingOptions {
        allow_dtd: false,
        ..roxmltree::ParsingOptions::default()
    };
    let doc = roxmltree::Document::parse_with_options(xml, opts).map_err(|e| {
        let p = e.pos();
        err(p.row, format!("not well-formed XML: {e}"))
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "fmiModelDescription" {
        return Err(err(
            line_of(&doc, root),
            format!(
                "the root element is <{}>, not <fmiModelDescription>",
                root.tag_name().name()
            ),
        ));
    }
    let fmi_version = root
        .attribute("fmiVersion")
        .ok_or_else(|| err(line_of(&doc, root), "<fmiModelDescription> has no fmiVersion"))?
        .to_string();
    let version = if fmi_version == "2.0" || fmi_version.starts_with("2.0.") {
        FmiVersion::V2
    } else if fmi_version.starts_with("3.") {
        FmiVersion::V3
    } else {
        return Err(err(
            line_of(&doc, root),
            format!(
                "fmiVersion=\"{fmi_version}\": shipland imports FMI 2.0 and FMI 3.0 co-simulation FMUs; export this one as FMI 2.0 or 3.0"
            ),
        ));
    };
    let token_attr = match version {
        FmiVersion::V2 => "guid",
        FmiVersion::V3 => "instantiationToken",
    };
    let token = root
        .attribute(token_attr)
        .ok_or_else(|| {
            err(
                line_of(&doc, root),
                format!("<fmiModelDescription> has no {token_attr}"),
            )
        })?
        .to_string();
    let mut md = ModelDescription {
        version,
        fmi_version,
        model_name: root.attribute("modelName").unwrap_or("").to_string(),
        description: root.attribute("description").unwrap_or("").to_string(),
        token,
        co_simulation: None,
        has_model_exchange: false,
        default_step: None,
        units: BTreeMap::new(),
        variables: Vec::new(),
    };
    let mut types: Types = BTreeMap::new();
    let state_attr = match version {
        FmiVersion::V2 => ("canGetAndSetFMUstate", "canSerializeFMUstate"),
        FmiVersion::V3 => ("canGetAndSetFMUState", "canSerializeFMUState"),
    };
    for n in root.children().filter(|n| n.is_element()) {
        match n.tag_name().name() {
            "CoSimulation" => {
                let id = n
                    .attribute("modelIdentifier")
                    .ok_or_else(|| err(line_of(&doc, n), "<CoSimulation> has no modelIdentifier"))?;
                md.co_simulation = Some(CoSimulation {
                    model_identifier: id.to_string(),
                    can_get_and_set_state: parse_bool(&doc, n, state_attr.0)?,
                    can_serialize_state: parse_bool(&doc, n, state_attr.1)?,
                    can_handle_variable_step: parse_bool(&doc, n, "canHandleVariableCommunicationStepSize")?,
                    can_be_instantiated_only_once_per_process: parse_bool(
                        &doc,
                        n,
                        "canBeInstantiatedOnlyOncePerProcess",
                    )?,
                    needs_execution_tool: parse_bool(&doc, n, "needsExecutionTool")?,
                });
            }
            "ModelExchange" => md.has_model_exchange = true,
            "DefaultExperiment" => md.default_step = parse_f64(&doc, n, "stepSize")?,
            "UnitDefinitions" => {
                for u in n.children().filter(|c| c.has_tag_name("Unit")) {
                    let name = u
                        .attribute("name")
                        .ok_or_else(|| err(line_of(&doc, u), "<Unit> has no name"))?
                        .to_string();
                    let mut def = UnitDefinition {
                        name: name.clone(),
                        base: [0; 8],
                        factor: 1.0,
                        offset: 0.0,
                        line: line_of(&doc, u),
                    };
                    if let Some(b) = u.children().find(|c| c.has_tag_name("BaseUnit")) {
                        for (i, sym) in shipland_framework::unit::BASE.iter().enumerate() {
                            if let Some(t) = b.attribute(*sym) {
                                def.base[i] = t.trim().parse::<i8>().map_err(|_| {
                                    err(
                                        line_of(&doc, b),
                                        format!("<BaseUnit {sym}=\"{t}\"> is not a small integer"),
                                    )
                                })?;
                            }
                        }
                        def.factor = parse_f64(&doc, b, "factor")?.unwrap_or(1.0);
                        def.offset = parse_f64(&doc, b, "offset")?.unwrap_or(0.0);
                    }
                    md.units.insert(name, def);
                }
            }
            "TypeDefinitions" => {
                for t in n.children().filter(|c| c.is_element()) {
                    let Some(name) = t.attribute("name") else { continue };
                    // FMI 2.0: <SimpleType name><Real unit/></SimpleType>; 3.0: <Float64Type name unit/>.
                    let holder = match version {
                        FmiVersion::V2 => t.children().find(|c| c.is_element()).unwrap_or(t),
                        FmiVersion::V3 => t,
                    };
                    types.insert(
                        name.to_string(),
                        (
                            holder.attribute("unit").map(str::to_string),
                            parse_f64(&doc, holder, "min")?,
                            parse_f64(&doc, holder, "max")?,
                        ),
                    );
                }
            }
            _ => {}
        }
    }
    let vars = root
        .children()
        .find(|n| n.has_tag_name("ModelVariables"))
        .ok_or_else(|| err(line_of(&doc, root), "no <ModelVariables>"))?;
    for v in vars.children().filter(|n| n.is_element()) {
        let var = match version {
            FmiVersion::V2 => variable_v2(&doc, v, &types)?,
            FmiVersion::V3 => variable_v3(&doc, v, &types)?,
        };
        if let Some(var) = var {
            md.variables.push(var);
        }
    }
    Ok(md)
}

fn causality(doc: &roxmltree::Document, n: roxmltree::Node) -> Result<Causality, MdError> {
    Ok(match n.attribute("causality").unwrap_or("local") {
        "parameter" => Causality::Parameter,
        "calculatedParameter" => Causality::CalculatedParameter,
        "structuralParameter" => Causality::StructuralParameter,
        "input" => Causality::Input,
        "output" => Causality::Output,
        "local" => Causality::Local,
        "independent" => Causality::Independent,
        other => return Err(err(line_of(doc, n), format!("unknown causality \"{other}\""))),
    })
}

fn variability(doc: &roxmltree::Document, n: roxmltree::Node, default: Variability) -> Result<Variability, MdError> {
    Ok(match n.attribute("variability") {
        None => default,
        Some("constant") => Variability::Constant,
        Some("fixed") => Variability::Fixed,
        Some("tunable") => Variability::Tunable,
        Some("discrete") => Variability::Discrete,
        Some("continuous") => Variability::Continuous,
        Some(other) => return Err(err(line_of(doc, n), format!("unknown variability \"{other}\""))),
    })
}

fn value_reference(doc: &roxmltree::Document, n: roxmltree::Node) -> Result<u32, MdError> {
    let t = n
        .attribute("valueReference")
        .ok_or_else(|| err(line_of(doc, n), "a variable without valueReference"))?;
    t.trim().parse().map_err(|_| {
        err(
            line_of(doc, n),
            format!("valueReference=\"{t}\" is not an unsigned integer"),
        )
    })
}

/// The type shipland wrote in an annotation of its own, if any.
fn shipland_annotation(n: roxmltree::Node) -> Option<String> {
    n.descendants()
        .find(|c| {
            (c.has_tag_name("Annotation") && c.attribute("type") == Some(crate::ANNOTATION))
                || (c.has_tag_name("Tool") && c.attribute("name") == Some(crate::ANNOTATION))
        })
        .and_then(|a| a.descendants().find(|c| c.has_tag_name("Port")))
        .and_then(|p| p.attribute("type").map(str::to_string))
}

type Types = BTreeMap<String, (Option<String>, Option<f64>, Option<f64>)>;

fn variable_v2(doc: &roxmltree::Document, v: roxmltree::Node, types: &Types) -> Result<Option<Variable>, MdError> {
    if !v.has_tag_name("ScalarVariable") {
        return Ok(None);
    }
    let line = line_of(doc, v);
    let name = v
        .attribute("name")
        .ok_or_else(|| err(line, "a <ScalarVariable> without name"))?
        .to_string();
    let tnode = v
        .children()
        .find(|c| c.is_element() && !c.has_tag_name("Annotations"))
        .ok_or_else(|| {
            err(
                line,
                format!("variable `{name}` has no type element (<Real>, <Integer>, …)"),
            )
        })?;
    let ty = match tnode.tag_name().name() {
        "Real" => VarType::Float64,
        "Integer" => VarType::Int32,
        "Boolean" => VarType::Boolean,
        "String" => VarType::String,
        "Enumeration" => VarType::Enumeration,
        other => {
            return Err(err(
                line_of(doc, tnode),
                format!("variable `{name}`: unknown type <{other}>"),
            ));
        }
    };
    let declared = tnode.attribute("declaredType").and_then(|t| types.get(t));
    let default_var = if ty == VarType::Float64 {
        Variability::Continuous
    } else {
        Variability::Discrete
    };
    Ok(Some(Variable {
        value_reference: value_reference(doc, v)?,
        description: v.attribute("description").unwrap_or("").to_string(),
        causality: causality(doc, v)?,
        variability: variability(doc, v, default_var)?,
        ty,
        start: tnode.attribute("start").map(str::to_string),
        unit: tnode
            .attribute("unit")
            .map(str::to_string)
            .or_else(|| declared.and_then(|d| d.0.clone())),
        min: parse_f64(doc, tnode, "min")?.or(declared.and_then(|d| d.1)),
        max: parse_f64(doc, tnode, "max")?.or(declared.and_then(|d| d.2)),
        dims: Vec::new(),
        variable_dims: None,
        shipland_type: shipland_annotation(v),
        name,
        line,
    }))
}

fn variable_v3(doc: &roxmltree::Document, v: roxmltree::Node, types: &Types) -> Result<Option<Variable>, MdError> {
    let line = line_of(doc, v);
    let ty = match v.tag_name().name() {
        "Float64" => VarType::Float64,
        "Float32" => VarType::Float32,
        "Int8" => VarType::Int8,
        "UInt8" => VarType::UInt8,
        "Int16" => VarType::Int16,
        "UInt16" => VarType::UInt16,
        "Int32" => VarType::Int32,
        "UInt32" => VarType::UInt32,
        "Int64" => VarType::Int64,
        "UInt64" => VarType::UInt64,
        "Boolean" => VarType::Boolean,
        "String" => VarType::String,
        "Binary" => VarType::Binary,
        "Enumeration" => VarType::Enumeration,
        "Clock" => VarType::Clock,
        _ => return Ok(None),
    };
    let name = v
        .attribute("name")
        .ok_or_else(|| err(line, "a variable without name"))?
        .to_string();
    let declared = v.attribute("declaredType").and_then(|t| types.get(t));
    let mut dims = Vec::new();
    let mut variable_dims = None;
    for d in v.children().filter(|c| c.has_tag_name("Dimension")) {
        match (d.attribute("start"), d.attribute("valueReference")) {
            (Some(s), _) => dims.push(
                s.trim()
                    .parse::<usize>()
                    .map_err(|_| err(line_of(doc, d), format!("<Dimension start=\"{s}\"> is not a size")))?,
            ),
            (None, Some(vr)) => variable_dims = Some(vr.to_string()),
            (None, None) => {
                return Err(err(
                    line_of(doc, d),
                    "a <Dimension> with neither start nor valueReference",
                ));
            }
        }
    }
    // Strings and binaries give their start values as <Start value=…/> children.
    let start = v.attribute("start").map(str::to_string).or_else(|| {
        let vals: Vec<&str> = v
            .children()
            .filter(|c| c.has_tag_name("Start"))
            .filter_map(|c| c.attribute("value"))
            .collect();
        (!vals.is_empty()).then(|| vals.join(" "))
    });
    let default_var = if ty.is_float() {
        Variability::Continuous
    } else {
        Variability::Discrete
    };
    Ok(Some(Variable {
        value_reference: value_reference(doc, v)?,
        description: v.attribute("description").unwrap_or("").to_string(),
        causality: causality(doc, v)?,
        variability: variability(doc, v, default_var)?,
        ty,
        start,
        unit: v
            .attribute("unit")
            .map(str::to_string)
            .or_else(|| declared.and_then(|d| d.0.clone())),
        min: parse_f64(doc, v, "min")?.or(declared.and_then(|d| d.1)),
        max: parse_f64(doc, v, "max")?.or(declared.and_then(|d| d.2)),
        dims,
        variable_dims,
        shipland_type: shipland_annotation(v),
        name,
        line,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    const V2: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="gain" guid="{abc}" someToolAttr="x">
  <CoSimulation modelIdentifier="gain" canGetAndSetFMUstate="true" canSerializeFMUstate="false">
    <SourceFiles><File name="gain.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="km"><BaseUnit m="1" factor="1000"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions><SimpleType name="Speed"><Real unit="m/s" min="0"/></SimpleType></TypeDefinitions>
  <LogCategories><Category name="logAll"/></LogCategories>
  <DefaultExperiment startTime="0" stepSize="0.01"/>
  <VendorAnnotations><Tool name="x"><Anything/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0" declaredType="Speed"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="1" causality="parameter" variability="fixed"><Real start="2" max="10"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="2" causality="output"><Integer/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="3"/></Outputs></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn reads_fmi2_and_passes_over_what_it_does_not_know() {
        let md = parse(V2).unwrap();
        assert_eq!(md.version, FmiVersion::V2);
        assert_eq!(md.token, "{abc}");
        let cs = md.co_simulation.unwrap();
        assert_eq!(cs.model_identifier, "gain");
        assert!(cs.can_get_and_set_state && !cs.can_serialize_state);
        assert_eq!(md.default_step, Some(0.01));
        assert_eq!(md.units["km"].factor, 1000.0);
        assert_eq!(md.units["m/s"].base, [0, 1, -1, 0, 0, 0, 0, 0]);
        let u = &md.variables[0];
        assert_eq!(
            (u.causality, u.ty, u.unit.as_deref(), u.min),
            (Causality::Input, VarType::Float64, Some("m/s"), Some(0.0))
        );
        let k = &md.variables[1];
        assert_eq!(
            (k.variability, k.start.as_deref(), k.max),
            (Variability::Fixed, Some("2"), Some(10.0))
        );
        assert_eq!(md.variables[2].variability, Variability::Discrete);
    }

    #[test]
    fn reads_fmi3_arrays_and_string_starts() {
        let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="tok">
  <CoSimulation modelIdentifier="m" canGetAndSetFMUState="true" canSerializeFMUState="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent"/>
    <Float64 name="p" valueReference="1" causality="output" start="0 0 0"><Dimension start="3"/>
      <Annotations><Annotation type="org.shipland"><Port type="Vec3"/></Annotation></Annotations></Float64>
    <String name="label" valueReference="2" causality="parameter" variability="fixed"><Start value="hi"/></String>
    <Float64 name="q" valueReference="3" causality="output"><Dimension valueReference="9"/></Float64>
  </ModelVariables>
</fmiModelDescription>"#;
        let md = parse(xml).unwrap();
        assert_eq!(md.version, FmiVersion::V3);
        assert!(md.co_simulation.unwrap().can_serialize_state);
        assert_eq!(md.variables[1].dims, vec![3]);
        assert_eq!(md.variables[1].shipland_type.as_deref(), Some("Vec3"));
        assert_eq!(md.variables[2].start.as_deref(), Some("hi"));
        assert_eq!(md.variables[3].variable_dims.as_deref(), Some("9"));
    }

    #[test]
    fn refusals_name_the_line() {
        assert_eq!(
            parse("<fmiModelDescription fmiVersion=\"1.0\" guid=\"x\"/>")
                .unwrap_err()
                .to_string(),
            "modelDescription.xml:1: fmiVersion=\"1.0\": shipland imports FMI 2.0 and FMI 3.0 co-simulation FMUs; export this one as FMI 2.0 or 3.0"
        );
        let e =
            parse("<fmiModelDescription fmiVersion=\"2.0\"\n guid=\"x\">\n<ModelVariables a=b/></fmiModelDescription>")
                .unwrap_err();
        assert!(
            e.to_string().starts_with("modelDescription.xml:3: not well-formed XML"),
            "{e}"
        );
        assert_eq!(
            parse("<a/>").unwrap_err().to_string(),
            "modelDescription.xml:1: the root element is <a>, not <fmiModelDescription>"
        );
    }
}
