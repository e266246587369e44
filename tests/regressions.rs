//! Regression tests: every failure found by the hardening work (the soak tests in
//! `tests/soak.rs`, `tests/large_inputs.rs` and `tests/atomic_output.rs`, the fuzz targets in
//! `fuzz/`, and the nothing-lost checks of `docs/hardening.md`), each named by what it protects
//! and commented with its origin.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use lieplan::testing::output::{OutputDir, OutputError};

mod common;
use common::{scratch, Scratch};

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .expect("read the folder")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    v.sort();
    v
}

/// Origin: nothing-lost check (docs/hardening.md): `lieplan plan` over earlier results in a
/// folder where `report.html` had become a folder exited 1 but had already renamed the new
/// trajectories and summary over the old ones. `OutputDir::commit` checked each final path
/// just before renaming it, so a refusal part-way left a mix of new and old files.
#[test]
fn a_commit_refused_part_way_replaces_no_earlier_file() {
    let dir = scratch("commit", Scratch::Empty);
    // an earlier run wrote a.csv and b.json; then b.json became a folder
    let mut earlier = OutputDir::new(&dir).unwrap();
    earlier.write("a.csv", b"old a").unwrap();
    earlier.write("b.json", b"old b").unwrap();
    earlier.commit().unwrap();
    fs::remove_file(dir.join("b.json")).unwrap();
    fs::create_dir(dir.join("b.json")).unwrap(); // in the way of the second file
    let listed = entries(&dir);
    let mut out = OutputDir::new(&dir).unwrap();
    out.write("a.csv", b"new a").unwrap();
    out.write("b.json", b"new b").unwrap();
    assert!(out.commit().is_err(), "b.json cannot replace a folder");
    assert_eq!(
        fs::read_to_string(dir.join("a.csv")).unwrap(),
        "old a",
        "a refused commit renames nothing"
    );
    assert_eq!(entries(&dir), listed, "no temporary file left");
    fs::remove_dir_all(&dir).unwrap();
}

/// Origin: the same check. The refusal said "output path …/report.html exists and is not a
/// folder" of a path that *is* a folder (`OutputError::NotADirectory` reused for the opposite
/// case).
#[test]
fn a_folder_in_the_way_of_an_output_file_is_called_a_folder() {
    let dir = scratch("isdir", Scratch::Empty);
    fs::create_dir(dir.join("summary.json")).unwrap();
    let mut out = OutputDir::new(&dir).unwrap();
    out.write("summary.json", b"{}").unwrap();
    let e: OutputError = out.commit().expect_err("a folder is in the way");
    let text = e.to_string();
    assert!(text.contains("summary.json"), "{text}");
    assert!(
        !text.contains("is not a folder"),
        "the path is a folder, the message says otherwise: {text}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

/// Origin: the same check, end to end through the binary.
#[test]
fn a_plan_refused_at_commit_leaves_earlier_results_whole() {
    let dir = scratch("commit-cli", Scratch::Empty);
    let config = dir.join("line.toml");
    let plan = |to_mm: f64| {
        fs::write(
            &config,
            format!(
                "[motion]\nperiod_s = 0.001\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 1000.0\n\
                 [path]\nline = {{ from_mm = [0.0, 0.0, 0.0], to_mm = [{to_mm}, 0.0, 0.0] }}\n\
                 [orientation]\nmethod = \"lie-algebra\"\ncompare = [\"geodesic\"]\n\
                 start = {{ euler_xyz_deg = [170.0, 10.0, 0.0] }}\nend = {{ euler_xyz_deg = [150.0, 30.0, 40.0] }}\n"
            ),
        )
        .unwrap();
        Command::new(env!("CARGO_BIN_EXE_lieplan"))
            .args(["plan", config.to_str().unwrap(), "--out"])
            .arg(dir.join("out"))
            .output()
            .expect("the binary runs")
    };
    assert!(plan(20.0).status.success());
    let out = dir.join("out");
    fs::remove_file(out.join("report.html")).unwrap();
    fs::create_dir(out.join("report.html")).unwrap();
    let before: Vec<(String, Vec<u8>)> =
        ["trajectory.csv", "trajectory-geodesic.csv", "summary.json"]
            .iter()
            .map(|f| (f.to_string(), fs::read(out.join(f)).unwrap()))
            .collect();
    let o = plan(30.0);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for (f, bytes) in &before {
        assert!(
            fs::read(out.join(f)).unwrap() == *bytes,
            "{f} was replaced by a run that failed"
        );
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// The spline cases of the million-plan soak run (`LIEPLAN_SOAK_SEED=7
/// LIEPLAN_SOAK_CASES=1000000 LIEPLAN_SOAK_MAX_TICKS=20000`), each as (case, points, [T, v, a]).
type SplineCase = (u64, &'static [[f64; 3]], [f64; 3]);

#[rustfmt::skip]
const CLOSEST_ON_SPLINE: &[SplineCase] = &[
    // seed 7, case 37539: spline of 0.1347 mm; tick 104: CSV position off the curve: 3.646622204762089e-3 (tolerance 1e-9)
    (
        37539,
        &[
            [-562.179640904464, 644.7439690423288, 281.26955613365055],
            [-562.2011695347468, 644.7673565701632, 281.269699013477],
            [-562.1934869880159, 644.7596795513476, 281.27265456923806],
            [-562.1987753862437, 644.7614441373285, 281.2742753033743],
            [-562.2185531234666, 644.7816540852052, 281.2744818030035],
            [-562.2135974831812, 644.7934597217734, 281.2739130724761],
        ],
        [0.0013253290192247725, 1.2307409902900617, 6.836979057418316],
    ),
    // seed 7, case 130963: spline of 5.076 mm; tick 2702: CSV position off the curve: 7.375136522192034e-2 (tolerance 1e-9)
    (
        130963,
        &[
            [239.9746428492618, 230.01607202359153, 866.4615767802065],
            [239.74244804314458, 229.68327815201067, 865.736458517174],
            [239.61125446180387, 229.10027863578452, 864.7322222690661],
            [239.60322747216273, 228.72801334921394, 864.202064001736],
            [239.65522807147747, 228.46200366635372, 864.0988851015605],
            [239.70132354218336, 228.46684726028687, 864.4926224047165],
            [239.72646747693753, 228.43022223253394, 864.679904933946],
            [239.7990838171802, 227.87188521529373, 864.67240246788],
            [239.80462381311517, 227.1383682299564, 864.1851956827282],
        ],
        [0.00022996042615127055, 225.29704658056528, 40.27337163952114],
    ),
    // seed 7, case 149805: spline of 0.07841 mm; tick 26: CSV position off the curve: 5.742704969037784e-4 (tolerance 1e-9)
    (
        149805,
        &[
            [-278.60064179924166, -339.4036615147427, -94.60346537931994],
            [-278.59190506526846, -339.40195964013975, -94.60348908230237],
            [-278.5900516152595, -339.39438318226036, -94.6156314963956],
            [-278.5911949399855, -339.3891498681854, -94.62509277049294],
            [-278.5820136645138, -339.3854873560535, -94.63020202101879],
            [-278.5716908288567, -339.38538160181827, -94.62932735373673],
            [-278.5704662704432, -339.38256808404765, -94.63534492740892],
            [-278.57379008497827, -339.3771186417359, -94.64730522800433],
        ],
        [0.00016674660547948147, 29.305388546830624, 14908.633288724881],
    ),
    // seed 7, case 342897: spline of 0.04137 mm; tick 18: CSV position off the curve: 1.8331939993128865e-4 (tolerance 1e-9)
    (
        342897,
        &[
            [-698.4059369891114, 608.023999548643, -155.39891961206467],
            [-698.4024144271217, 608.031392942227, -155.3985038805418],
            [-698.4040654422788, 608.0375622538637, -155.39485176035092],
            [-698.4058609913445, 608.0409087604505, -155.39250630228906],
            [-698.4042365563037, 608.0399669319467, -155.394090825314],
            [-698.4028178423068, 608.040752455574, -155.3936440985595],
            [-698.4036114307892, 608.0464472786805, -155.38756266646382],
            [-698.4046052812397, 608.0511631120454, -155.3819536973137],
        ],
        [0.0038233527963565423, 3.146736857431304, 9.38723263286392],
    ),
    // seed 7, case 381391: spline of 4.362 mm; tick 14: CSV position off the curve: 2.7099897358113766e-2 (tolerance 1e-9)
    (
        381391,
        &[
            [703.3436009732503, -936.6893447546164, 609.7160619639371],
            [703.6771258840337, -935.1983310307709, 608.9397801548753],
            [703.9713910432662, -934.853496719377, 608.7839605483521],
            [705.2234397140165, -935.5846598785636, 608.69988284903],
            [705.6685666943803, -935.6756721389113, 608.4161921173385],
        ],
        [0.001024543525475717, 19.218862082349965, 2962.5825483811414],
    ),
    // seed 7, case 383051: spline of 1.289 mm; tick 12: CSV position off the curve: 2.4818310232684514e-2 (tolerance 1e-9)
    (
        383051,
        &[
            [-265.8197177134183, -514.629975764443, -688.3976209900159],
            [-265.8313936503261, -514.3791104767357, -688.4828542783438],
            [-266.02320820112027, -514.1589608503314, -688.3928674312668],
            [-266.07391566406403, -514.0717699870835, -688.347701129801],
            [-265.9299534483051, -513.9594167222708, -688.4465110445675],
            [-265.65403992426354, -513.8782120570548, -688.6398001401791],
        ],
        [0.007013605196783221, 24.017956928469225, 644.5369873183166],
    ),
    // seed 7, case 443409: spline of 0.2001 mm; tick 232: CSV position off the curve: 9.387707813930392e-3 (tolerance 1e-9)
    (
        443409,
        &[
            [832.6619325436416, -65.97813252816022, 934.8174370531254],
            [832.6583235668392, -66.00341344288816, 934.8190044766006],
            [832.661421330006, -66.00031178763314, 934.8201147031897],
            [832.6600827538381, -66.00254296276141, 934.8228157430767],
            [832.6437701319298, -66.03856833570954, 934.8265168746752],
        ],
        [0.00041903022936654223, 2.198261266422769, 5.2936602266876855],
    ),
    // seed 7, case 468671: spline of 21.59 mm; tick 1056: CSV position off the curve: 1.0883250715866974e-2 (tolerance 1e-9)
    (
        468671,
        &[
            [444.4146737807605, -172.9670701746942, -21.952842986254844],
            [447.5700601426469, -172.16065868124025, -17.662716709248386],
            [447.66438974751884, -172.72401278817242, -17.532543462800753],
            [447.5300472184273, -173.66700847787598, -19.230884749185513],
            [449.5435140853555, -173.35700471856669, -17.65932337127561],
            [451.921716646914, -172.49417897163178, -13.702406481168246],
        ],
        [0.0008200546870357669, 27.363412904034146, 326.3269374055406],
    ),
    // seed 7, case 540169: spline of 0.2461 mm; tick 28: CSV position off the curve: 7.882404739605391e-4 (tolerance 1e-9)
    (
        540169,
        &[
            [-114.8837857398763, -324.5303934984404, 331.7028550025519],
            [-114.83599648688454, -324.56653090989244, 331.65541261788394],
            [-114.81418924536233, -324.5913393281039, 331.64839567022733],
            [-114.82825559117396, -324.607051691313, 331.69823101902216],
            [-114.80492566872948, -324.6379856285453, 331.65732136327944],
        ],
        [0.0013065623031242762, 1.383076179397044, 10.870705043634635],
    ),
    // seed 7, case 681305: spline of 7.364e+03 mm; tick 99: CSV position off the curve: 1.4174727181696647e2 (tolerance 1e-9)
    (
        681305,
        &[
            [-19.77545287645728, 93.5861259109482, 829.7719467143704],
            [-8.23946686953036, -167.657430108239, 848.3341319226001],
            [-834.422005297293, -58.40890438165991, 1628.734635719029],
            [-690.5883285909999, -215.21616092033906, 1520.321808428832],
            [-1844.8638263653584, -138.96059658398508, 3179.128022845596],
        ],
        [0.009944180991455272, 1458.8996499455743, 4459.089898867624],
    ),
    // seed 7, case 728229: spline of 0.09112 mm; tick 30: CSV position off the curve: 9.005628397094406e-4 (tolerance 1e-9)
    (
        728229,
        &[
            [885.2616578487944, -633.9411809458483, 474.9083655788226],
            [885.2601490754404, -633.9553557207264, 474.90182226360264],
            [885.2630525425031, -633.970983761053, 474.8797953893628],
            [885.2616018445672, -633.983175663671, 474.86699331869613],
            [885.2577856067957, -633.9817930550772, 474.8724109527011],
            [885.2597740547141, -633.9872966711737, 474.8591922252861],
        ],
        [0.000610499302677858, 4.090838370418722, 5233.43066642904],
    ),
    // seed 7, case 740333: spline of 247.3 mm; tick 196: CSV position off the curve: 1.3125128206504177e0 (tolerance 1e-9)
    (
        740333,
        &[
            [358.56723238017133, -469.15331578123846, -200.35188887233178],
            [309.46703278141223, -490.1651779840992, -190.1862298782767],
            [300.82668555047826, -496.5699106933955, -189.03177050508947],
            [301.31539551773625, -498.4609698072049, -189.93015572851724],
            [293.7964896338259, -505.65766102873425, -186.73159042493992],
            [252.9133847155868, -525.82637156046, -173.7556751403207],
            [224.09195193304123, -538.4652555036563, -175.9796445068854],
            [206.76092416110163, -545.5108135621533, -194.05011288955382],
        ],
        [0.007025863068758989, 53.992395635618536, 54.89147241435885],
    ),
    // seed 7, case 782325: spline of 0.07829 mm; tick 2: CSV position off the curve: 8.537582610392728e-5 (tolerance 1e-9)
    (
        782325,
        &[
            [822.5450072811626, -595.3132976455902, 838.309771849798],
            [822.5452971768628, -595.3285306520298, 838.3099046070146],
            [822.5435131707404, -595.3319487608693, 838.3096191237809],
            [822.5372255627191, -595.3303299913838, 838.308406296918],
            [822.5303472756519, -595.3280362568212, 838.3074632925485],
            [822.5225765209748, -595.3317590249, 838.3071502297618],
            [822.5180104619825, -595.3408432228289, 838.3073827903912],
            [822.5163365565783, -595.364928918725, 838.3075952921622],
        ],
        [0.006497727065226616, 1576.6065851677986, 5.507693420969335],
    ),
    // seed 7, case 789143: spline of 609.7 mm; tick 1830: CSV position off the curve: 5.1450104399554935e0 (tolerance 1e-9)
    (
        789143,
        &[
            [482.09740618673396, 602.6394401818874, -746.3070286336545],
            [399.4733264814738, 684.484428136315, -836.4332284410218],
            [348.65487988134356, 691.9207410079246, -870.8638155927812],
            [312.3963052770559, 738.3376734211229, -835.7073298009434],
            [314.9239385886969, 780.886971494213, -787.5410451080788],
            [312.33355205617806, 718.7216669556424, -808.446057303574],
            [290.08205905981595, 611.2963736243164, -880.2087088332632],
        ],
        [0.0008700874356537576, 684.9348464822449, 842.8290345970903],
    ),
    // seed 7, case 852409: spline of 237.7 mm; tick 2548: CSV position off the curve: 5.437603189517619e-1 (tolerance 1e-9)
    (
        852409,
        &[
            [357.1183707156318, -990.4829184396838, 306.47031998360376],
            [363.0220000881755, -980.2566261052574, 302.81297066890306],
            [375.8896373309771, -972.6193610809227, 299.32732077117083],
            [411.07887037337485, -957.1854111965254, 290.3770097345433],
            [448.4170694599551, -943.5436106315163, 280.1326186769869],
            [471.2281956502809, -935.9558293306976, 271.9346329365774],
            [470.7217956191968, -935.5439492151618, 268.6899741564637],
            [460.81584918783426, -937.0642707172273, 268.92793742521155],
            [454.7759613800039, -936.738514288661, 269.6983788679539],
            [459.7417174338733, -930.8549452423391, 269.60104438280325],
            [492.15225463242854, -914.8922200096071, 265.84071499088026],
        ],
        [0.00032999981153792316, 254.1573884990661, 9006.034342736832],
    ),
    // seed 7, case 857049: spline of 216.2 mm; tick 553: CSV position off the curve: 4.454319638953592e0 (tolerance 1e-9)
    (
        857049,
        &[
            [647.0714352025126, 937.7431344882106, 951.8835903090865],
            [684.1393674082989, 936.2218985039923, 946.0611742516785],
            [682.0641490737253, 925.5244478533817, 950.8851273266495],
            [711.1583483492884, 969.8374948514914, 932.4921076666584],
            [750.7067776362647, 1008.4201671297599, 912.253185207664],
            [771.9563058323777, 1013.1142431532378, 902.7050251942164],
        ],
        [0.0011657872924597291, 1962.9600738288934, 397.9406891001622],
    ),
    // seed 7, case 859329: spline of 0.01244 mm; tick 75: CSV position off the curve: 2.7167326252216557e-4 (tolerance 1e-9)
    (
        859329,
        &[
            [69.97743938489036, 706.0710544471106, -320.28200113431615],
            [69.97825178194039, 706.0706854168617, -320.2812822419601],
            [69.97821682916653, 706.0712590318196, -320.280404260883],
            [69.9791206086918, 706.0703989159325, -320.27982454374904],
            [69.98024808782563, 706.0690344883446, -320.2797587033502],
            [69.98113939813726, 706.0684033495312, -320.27917660134204],
            [69.98132974915325, 706.0689110456609, -320.27832128406084],
            [69.98254917763873, 706.0685219821497, -320.2774092018038],
            [69.98453958171781, 706.0667621386273, -320.2771738386926],
        ],
        [0.0005147768831925697, 1948.4815615257066, 25.366783446567144],
    ),
    // seed 7, case 862415: spline of 0.1995 mm; tick 5: CSV position off the curve: 2.082341948130829e-3 (tolerance 1e-9)
    (
        862415,
        &[
            [976.5041231545782, -826.429565481361, 795.614269579554],
            [976.527102676155, -826.4213315406417, 795.6121635641088],
            [976.5468647789975, -826.4225699616657, 795.6132925323418],
            [976.5435275912419, -826.4200881891259, 795.6141679658232],
            [976.5342977409468, -826.4100066705394, 795.6125883178008],
            [976.5313115578127, -826.3959198646984, 795.6094603318408],
            [976.5422608121812, -826.3601482156298, 795.6004820128877],
            [976.5594302082723, -826.3138657614159, 795.5891142421264],
            [976.5565783902449, -826.2931061709562, 795.5850459895705],
        ],
        [0.0019122288814951115, 271.81682369689827, 1458.0118012270398],
    ),
    // seed 7, case 919909: spline of 789.5 mm; tick 660: CSV position off the curve: 9.65922643585436e0 (tolerance 1e-9)
    (
        919909,
        &[
            [-296.55813911685135, -675.2223067105607, -154.27289562393122],
            [-354.7990427637928, -718.5670389379619, -272.3924427061376],
            [-380.4277551580857, -676.710910294038, -338.6351896029798],
            [-391.44012826032235, -533.3857153429789, -408.7172240326176],
            [-389.11093759917105, -427.6013657898254, -460.18949503575163],
            [-391.7251453985234, -441.01395556864344, -494.5442595176089],
            [-397.166113365396, -466.8899264905559, -514.3890876834319],
            [-398.06984150093876, -425.6342183359859, -522.3946213096235],
            [-392.6087389940478, -317.05488916910065, -523.6058658279512],
        ],
        [0.009690984595016772, 1002.7881622054862, 65.6381270013727],
    ),
    // seed 7, case 922251: spline of 10.43 mm; tick 45: CSV position off the curve: 5.422328882054086e-2 (tolerance 1e-9)
    (
        922251,
        &[
            [-658.1351667592567, -810.8872480725012, 717.6619669582591],
            [-658.4659040387263, -810.6562018161999, 717.4243533249554],
            [-658.6847111022818, -810.9316377171175, 717.6291211401067],
            [-658.7163652699651, -812.1822217871195, 718.6031543151063],
            [-658.5879764002729, -813.762950563329, 719.8436575551846],
            [-658.4901316355633, -814.8889531003177, 720.7489980512103],
            [-658.4488312205549, -815.8294312588322, 721.5426058622727],
            [-658.5190707042998, -816.3269298977021, 722.0209134738303],
            [-658.6294634223092, -816.2779552744879, 722.0219654021354],
            [-658.6324954247169, -816.0799983186312, 721.7691968337734],
            [-658.2357865485915, -816.3740971857696, 721.5933692172778],
            [-657.5786871335004, -817.3415562901665, 721.8556452920477],
        ],
        [0.0023627036175150463, 560.1116332831355, 3064.652685451629],
    ),
    // seed 7, case 922421: spline of 1.312e+03 mm; tick 162: CSV position off the curve: 1.0786383880927845e1 (tolerance 1e-9)
    (
        922421,
        &[
            [-947.884119053759, 211.87250611880557, 486.65868736474476],
            [-916.4222002405988, -126.94934705473543, 315.0603434147031],
            [-922.9818674024748, -228.43551680689916, 307.16254702964284],
            [-952.353186348996, -228.8112991150142, 381.12236097554495],
            [-1007.2256740278933, -297.7601759717562, 455.26819738966725],
            [-1052.9632786246107, -413.8675500207006, 478.0207500492973],
            [-1097.7397082548705, -486.8148124230297, 522.7767724944247],
            [-1174.6880827972614, -470.3858237133327, 682.1306276139563],
        ],
        [0.0001902548822313436, 4277.354524317755, 22709.325904813486],
    ),
    // seed 7, case 928457: spline of 1.095 mm; tick 1: CSV position off the curve: 1.7788957166127568e-2 (tolerance 1e-9)
    (
        928457,
        &[
            [-694.8461516672248, -972.8502698567862, -141.22029997727998],
            [-694.8126372276697, -972.7087736768879, -141.11922323858263],
            [-694.7711060790199, -972.6704330747418, -141.08976859045052],
            [-694.7288643067611, -972.6765019498832, -141.0911539136141],
            [-694.6240584007876, -972.746523785455, -141.13320516361355],
            [-694.5449651151403, -972.8014219689534, -141.16717487850224],
            [-694.4981899785324, -972.8212459799212, -141.17898326146883],
            [-694.4394125748464, -972.8171757132119, -141.1743700224294],
            [-694.3887915761602, -972.7640968026215, -141.1364765152751],
            [-694.3413758979679, -972.6408001250057, -141.0485422239554],
            [-694.3193656677424, -972.5733020970987, -140.99850821787575],
            [-694.2949805890378, -972.5219164552084, -140.95777029199294],
            [-694.2623419204053, -972.4892545814866, -140.92781749975666],
        ],
        [0.006052752543279998, 11.664201387263411, 4122.734728972331],
    ),
    // seed 7, case 990801: spline of 0.3535 mm; tick 26: CSV position off the curve: 3.0251230510861866e-4 (tolerance 1e-9)
    (
        990801,
        &[
            [-366.050571241451, -843.3590391294895, 8.079159324677038],
            [-366.0081671503926, -843.4165609387325, 8.092420751840873],
            [-366.00212271334476, -843.4350812954245, 8.09275119042751],
            [-366.06256867155065, -843.4461357621959, 8.061997751861218],
            [-366.09510585482985, -843.4779087901507, 8.037433943038181],
            [-366.1047593652912, -843.5311499988044, 8.012555969234581],
            [-366.06527296963446, -843.583319070919, 7.993264201894807],
        ],
        [0.0028251258012179344, 1262.4441682311356, 1.0009610117495331],
    ),
    // seed 7, case 998493: spline of 133.5 mm; tick 1392: CSV position off the curve: 1.7100630706628203e-1 (tolerance 1e-9)
    (
        998493,
        &[
            [945.0876925801502, -682.2045854235405, 418.29460245367625],
            [935.5197275131443, -665.0702080916839, 418.7547849466455],
            [928.7179246616676, -654.1478399131923, 419.4768555749304],
            [921.139339707104, -645.7356653061431, 421.4800284151909],
            [917.495874452844, -644.3848013981379, 423.2978628630074],
            [913.0113288965689, -646.3543732251163, 426.6608468266],
            [908.6663124844408, -649.8200313873009, 430.2828987374484],
            [906.5389079448646, -649.3306660574668, 431.27373983584164],
            [902.5978985865128, -642.2421489721986, 431.00575400335225],
            [899.2111974286508, -631.2585617161972, 429.10845489776415],
            [896.6451856638649, -621.0135060005159, 426.9828356850856],
            [894.3817753642705, -611.0405546288604, 424.71171071465994],
            [892.5886907759954, -602.7624007466826, 422.59283831977916],
            [892.0498343516575, -600.6343894217594, 421.6374086791375],
            [892.5876232259651, -604.0088137192058, 421.9383325739428],
            [893.3371926443775, -608.4222791632636, 422.5654025923413],
            [894.3651871950092, -614.4987425367531, 423.45024814403234],
            [894.8032764227921, -617.5044030592933, 423.68630290261206],
        ],
        [0.000747957387925267, 290.5040175756161, 277.0271007371725],
    ),
];

/// Origin: `tests/soak.rs`, seed 7, the 24 cases listed above, all through `run::run` with the
/// CSV read back: every placed point X_k lies on the curve (|X_k − X(u_k)| ~ 1e-13 mm), but
/// `Curve::closest_parameter(X_k)` returned a parameter whose point is 0.09 µm to 769 mm away
/// (case 681305, a 7.4 m spline: 142 mm at tick 99). `Section::new` uses it for `start_mm` and
/// `end_mm`, so a start given on the curve can be moved along it, or onto another branch.
/// Cause: four samples per span (`spline.rs`, `SAMPLES_PER_SPAN`); where a span turns back on
/// itself the distance to the point has several minima inside one span, and the samples either
/// side of the true one (distance 0) are not a local minimum of the sampled distances, so
/// `nearest::closest` never refines it.
#[test]
fn closest_parameter_of_a_point_on_a_spline_finds_it() {
    use lieplan::profile::{Limits, Profile};
    use lieplan::testing::path::{fit_spline, Section};
    use nalgebra::Vector3;
    let mut misses = Vec::new();
    for (case, points, [t, v, a]) in CLOSEST_ON_SPLINE {
        let points: Vec<Vector3<f64>> = points.iter().map(|p| Vector3::from(*p)).collect();
        let curve = fit_spline(&points).unwrap();
        let section = Section::new(curve, None, None, Some(points[0])).unwrap();
        let limits = Limits {
            period_s: *t,
            max_velocity_mm_s: *v,
            max_acceleration_mm_s2: *a,
            max_jerk_mm_s3: None,
        };
        let profile = Profile::new(section.length_mm, &limits).unwrap();
        let mut cursor = section.cursor();
        let mut worst = (0.0f64, 0);
        for k in 0..=profile.n() {
            let placed = cursor.at(profile.distance_mm(k)).unwrap();
            let on = (section.curve.point(placed.u) - placed.position).norm();
            assert!(
                on < 1e-9,
                "case {case}, tick {k}: X_k is {on:e} mm off the curve"
            );
            let u = section.curve.closest_parameter(&placed.position);
            let d = (section.curve.point(u) - placed.position).norm();
            if d > worst.0 {
                worst = (d, k);
            }
        }
        // the point is on the curve: its nearest curve point is itself, to round-off
        if worst.0 >= 1e-9 {
            misses.push(format!("case {case}: {:e} mm at tick {}", worst.0, worst.1));
        }
    }
    assert!(misses.is_empty(), "closest_parameter misses: {misses:#?}");
}

/// Origin: `tests/soak.rs`, seed 7, the million-plan run: the worst end-pose error of all
/// checks was 0.997 of the 1e-12 contract, from Euler angles within 1e-12 rad of gimbal lock
/// (β = ±π/2). Below `tol::EULER_GIMBAL_COS` = 1e-12, `so3::to_euler_xyz` sets γ = 0, and
/// euler-xyz then reproduces A_N only to cos β entrywise (up to π·1e-12 in angle). This test
/// holds the contract at the worst point found by a search of 2·10⁶ draws just inside the
/// threshold.
#[test]
fn euler_xyz_end_pose_near_gimbal_lock_keeps_the_contract() {
    use lieplan::so3;
    use lieplan::Method;
    use nalgebra::Rotation3;
    for (alpha, beta, gamma) in [
        (-1.5664224953115504, 1.5707963267938976, 2.51704530294005),
        (
            0.7,
            std::f64::consts::FRAC_PI_2 - 9e-13,
            std::f64::consts::PI,
        ),
        (0.7, -(std::f64::consts::FRAC_PI_2 - 9e-13), -3.1),
    ] {
        let end = so3::from_euler_xyz(alpha, beta, gamma);
        let i = Method::EulerXyz.interpolator(&Rotation3::identity(), &end);
        let e = (i.pose(1.0).matrix() - end.matrix()).amax();
        assert!(e <= 1e-12, "A_N off by {e:e} at ({alpha}, {beta}, {gamma})");
    }
}

/// The same points to round-off, as the fix of c6d080b gives (γ snapped to 0 only at
/// cos β = 0; measured 2.2e-16 on the draws of the test above).
#[test]
fn euler_angles_round_trip_to_round_off_near_gimbal_lock() {
    use lieplan::so3;
    for d in [1e-15, 1e-14, 1e-13, 5e-13, 9e-13] {
        for gamma in [1.0, 3.0, -3.1, std::f64::consts::PI] {
            let r = so3::from_euler_xyz(0.7, std::f64::consts::FRAC_PI_2 - d, gamma);
            let (a, b, g) = so3::to_euler_xyz(&r);
            let e = (so3::from_euler_xyz(a, b, g).matrix() - r.matrix()).amax();
            assert!(
                e < 1e-15,
                "d = {d:e}, gamma = {gamma}: round trip off by {e:e}"
            );
        }
    }
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// Origin: fuzz target `plan`, slow unit 46ec283d (saved as
/// `tests/data/fuzz_extra_array_values.toml`): `end_mm = [300.0, 40.0, 50, 40.0, 53.6]` was
/// accepted as [300, 40, 50]. serde's fixed-size arrays read the first N values and toml does
/// not refuse the rest, so every `[f64; 3]`, `[f64; 4]`, `[[f64; 3]; 3]` and `[f64; 6]` of the
/// config silently drops extra values.
#[test]
fn an_array_with_extra_values_is_refused_by_name() {
    use lieplan::config::Config;
    let path = data("fuzz_extra_array_values.toml");
    let text = fs::read_to_string(&path).unwrap();
    // both arrays are too long: the refusal names the one toml reaches first, by line and column
    let refused = |text: &str| match Config::parse(text, &path) {
        Ok(c) => panic!(
            "accepted: to_mm = {:?}, start = {:?}",
            c.path.line.map(|l| l.to_mm),
            c.orientation.start.euler_xyz_deg
        ),
        Err(e) => e.to_string(),
    };
    let first = refused(&text);
    assert!(
        first.contains("fuzz_extra_array_values.toml:15:27:"),
        "{first}"
    );
    assert!(
        first.contains("invalid length 4, expected exactly 3 values"),
        "{first}"
    );
    let start_fixed = text.replace("[0.0, 0.0, 0.0, 45.0]", "[0.0, 0.0, 0.0]");
    let second = refused(&start_fixed);
    assert!(
        second.contains("fuzz_extra_array_values.toml:11:"),
        "{second}"
    );
    assert!(
        second.contains("invalid length 4, expected exactly 3 values"),
        "{second}"
    );
    let both_fixed = start_fixed.replace("[10.0, 0.0, 0.0, 99.0]", "[10.0, 0.0, 0.0]");
    assert!(Config::parse(&both_fixed, &path).is_ok());
}

/// Origin: the fuzz slow unit above, read by hand: `lieplan plan … | head -1` panicked with
/// "failed printing to stdout: Broken pipe" and exit status 101 (after committing the results).
/// `println!` panics when stdout is closed; the issue asks for exit 0, 1 or 2, never 101.
#[test]
fn a_closed_stdout_is_no_panic() {
    use std::process::Stdio;
    let dir = scratch("pipe", Scratch::Empty);
    let config = dir.join("line.toml");
    fs::write(
        &config,
        "[motion]\nperiod_s = 0.001\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 1000.0\n\
         [path]\nline = { from_mm = [0.0, 0.0, 0.0], to_mm = [20.0, 0.0, 0.0] }\n\
         [orientation]\nmethod = \"geodesic\"\nstart = { euler_xyz_deg = [0.0, 0.0, 0.0] }\n\
         end = { euler_xyz_deg = [0.0, 0.0, 10.0] }\n",
    )
    .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["plan", config.to_str().unwrap(), "--no-report", "--out"])
        .arg(dir.join("out"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    drop(child.stdout.take()); // the reader goes away, as `| head -0` would
    let o = child.wait_with_output().expect("the binary ends");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_ne!(o.status.code(), Some(101), "panicked: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    // a reader that went away is no failure: exit 0, and the results are committed whole
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let out = dir.join("out");
    let manifest = common::manifest::files(&out);
    for name in ["trajectory.csv", "summary.json"] {
        assert!(manifest.iter().any(|l| l == name), "{name} in {manifest:?}");
        assert!(out.join(name).is_file(), "{name}");
    }
    let rows = fs::read_to_string(out.join("trajectory.csv"))
        .unwrap()
        .lines()
        .count();
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        rows as u64,
        summary["n"].as_u64().unwrap() + 2,
        "header + N + 1 rows"
    );
    fs::remove_dir_all(&dir).unwrap();
}

/// Origin: fuzz target `plan`, slow unit 46ec283d (`tests/data/fuzz_slow_cusp.toml`): a
/// degree-5 fit through 7 scattered points, 1953 ticks over 296 mm, took 31 s (16 ms a tick,
/// against ~1 µs on the demo's quadratic), all of it in the adaptive quadrature: the fit's
/// terms in dX/du are 10⁶ times its speed, round-off kept every panel from meeting the 1e-13
/// tolerance, and every tick bisected to the panel cap (docs/hardening.md, finding 8). Its
/// speed is a benchmark (`benches/path.rs`, `wild_quintic`); here: the arc lengths the fix
/// gives (a noise floor in the quadrature, validated pieces) are still exact, against an
/// independent composite 5-point Gauss-Legendre rule on 10⁵ panels (which agrees with 10³ to
/// 10⁶ panels to 3e-12 mm). The bound, 5e-8 mm, is what the fit's round-off allows: one ulp of
/// its terms (5e-7 mm/mm) over the 1.9 mm of u planned; measured 4.3e-9 mm.
#[test]
fn a_wild_quintic_fit_keeps_exact_arc_lengths() {
    use lieplan::testing::planner::PlanSetup;
    use lieplan::{Plan, PlanConfig, WriteOptions};
    let path = data("fuzz_slow_cusp.toml");
    let prepared = PlanSetup::new(&PlanConfig::read(&path).unwrap()).unwrap();
    let section = &prepared.section;
    let (a, b) = (
        section.u_start.min(section.u_end),
        section.u_start.max(section.u_end),
    );
    // 5-point Gauss-Legendre nodes and weights in closed form
    let r = (10.0f64 / 7.0).sqrt();
    let (x1, x2) = ((5.0 - 2.0 * r).sqrt() / 3.0, (5.0 + 2.0 * r).sqrt() / 3.0);
    let s70 = 70.0f64.sqrt();
    let (w1, w2) = ((322.0 + 13.0 * s70) / 900.0, (322.0 - 13.0 * s70) / 900.0);
    let nodes = [
        (-x2, w2),
        (-x1, w1),
        (0.0, 128.0 / 225.0),
        (x1, w1),
        (x2, w2),
    ];
    let arc = |lo: f64, hi: f64, panels: usize| -> f64 {
        let h = (hi - lo) / panels as f64;
        let mut sum = 0.0;
        for k in 0..panels {
            let m = lo + (k as f64 + 0.5) * h;
            for (x, w) in nodes {
                sum += w * 0.5 * h * section.curve.derivative(m + 0.5 * h * x).norm();
            }
        }
        sum
    };
    let independent = arc(a, b, 100_000);
    let diff = (section.length_mm - independent).abs();
    assert!(
        diff < 5e-8,
        "length {} against {independent}: {diff:.2e}",
        section.length_mm
    );
    // and the whole plan runs, every tick placed at its S_k (the cursor's own check)
    let dir = scratch("cusp", Scratch::Empty);
    let mut out = OutputDir::new(&dir.join("out")).unwrap();
    let plan = Plan::from_setup(prepared, path.clone()).unwrap();
    let options = WriteOptions {
        report: false,
        ..WriteOptions::default()
    };
    plan.write_into(&mut out, &options).unwrap();
    assert_eq!(plan.profile().n(), 1952);
    // and the user is told that this fit is no sound one
    let warned = plan
        .summary()
        .warnings
        .iter()
        .any(|w| w.contains("terms cancel"));
    assert!(warned, "{:?}", plan.summary().warnings);
    drop(out);
    fs::remove_dir_all(&dir).unwrap();
}

/// `lieplan scan` on a tests/data config that must be refused: exit 1 and nothing written;
/// returns the message.
fn scan_refusal(config: &str) -> String {
    let dir = scratch(config, Scratch::Empty);
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["scan", data(config).to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(!dir.join("out").exists(), "a refused scan writes nothing");
    fs::remove_dir_all(&dir).unwrap();
    stderr
}

/// Origin: fuzz target `scan`, timeout a912932f (`tests/data/fuzz_scan_kink.*`): mistyped
/// points make line 3's orientation change by nearly a step. Slowing the line 12.8-fold only
/// lowered its angular speed from 767 to 474 deg/s, and each further round cut the speed
/// 5-fold more (13.8 million ticks by the 5th round, 35 s) before another refusal. No speed
/// keeps the limit there: the scan is refused at the first round that shows it, naming the
/// line, where, and by how much (docs/hardening.md, finding 11), and the fit's key with the
/// config file (the surface's kink is the fit's, issue 35).
#[test]
fn an_orientation_step_on_a_scan_line_is_refused_not_slowed_for_ever() {
    let stderr = scan_refusal("fuzz_scan_kink.toml");
    assert!(
        stderr.starts_with("error: ")
            && stderr.contains(
                "fuzz_scan_kink.toml: sections.fit: line 3 (section 3): the tool orientation changes by nearly a step at 475.1"
            ),
        "{stderr}"
    );
    // the local slowdown's first round (the default) caps the tick where it turns fastest
    // by the same factor as the whole-line rule did, so it finds the step as soon
    assert!(
        stderr.contains("from 766.5") && stderr.contains("to 474.1"),
        "{stderr}"
    );
}

/// The mistyped points of both fuzz configs above are spikes: with the outlier rejection on
/// (the default; the configs turn it off to keep the step refusal tested), they are rejected,
/// each named by its file line, and the scans plan.
#[test]
fn the_fuzzed_spikes_are_rejected_and_the_scans_plan() {
    for (config, lines) in [("fuzz_scan_fold", "line 100"), ("fuzz_scan_kink", "line ")] {
        let text = fs::read_to_string(data(&format!("{config}.toml")))
            .unwrap()
            .replace("outlier_threshold = \"off\"", "");
        let dir = scratch(&format!("{config}-rejected"), Scratch::Empty);
        fs::create_dir_all(&dir).unwrap();
        fs::copy(
            data(&format!("{config}.csv")),
            dir.join(format!("{config}.csv")),
        )
        .unwrap();
        fs::write(dir.join("scan.toml"), text).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
            .args(["scan", dir.join("scan.toml").to_str().unwrap(), "--out"])
            .arg(dir.join("out"))
            .output()
            .expect("the binary runs");
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(0), "{config}: {stderr}");
        let summary = fs::read_to_string(dir.join("out/summary.json")).unwrap();
        assert!(
            summary.contains("rejected as outliers") && summary.contains(lines),
            "{config}: {summary}"
        );
        fs::remove_dir_all(&dir).unwrap();
    }
}

/// Origin: fuzz target `scan`, slow unit 806bc6af (`tests/data/fuzz_scan_fold.*`): a folded
/// surface turned line 2 at 711 rad/s at full speed. The first slowdown round cut its speed
/// 680-fold for a 15-fold drop in angular speed, and the second planned 93 million ticks
/// (45 s) before the step was seen. Rounds now cut the speed at most 16-fold and must drop the
/// angular speed to √f of its last value: refused at once, the first line in scan order named.
#[test]
fn a_folded_scan_surface_is_refused_at_once() {
    let stderr = scan_refusal("fuzz_scan_fold.toml");
    assert!(
        stderr.starts_with("error: ")
            && stderr.contains(
                "fuzz_scan_fold.toml: sections.fit: line 0 (section 0): the tool orientation changes by nearly a step at 9.23"
            ),
        "{stderr}"
    );
}
