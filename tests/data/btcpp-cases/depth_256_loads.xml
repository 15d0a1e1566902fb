<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
<Inverter name="inv1">
<Inverter name="inv2">
<Inverter name="inv3">
<Inverter name="inv4">
<Inverter name="inv5">
<Inverter name="inv6">
<Inverter name="inv7">
<Inverter name="inv8">
<Inverter name="inv9">
<Inverter name="inv10">
<Inverter name="inv11">
<Inverter name="inv12">
<Inverter name="inv13">
<Inverter name="inv14">
<Inverter name="inv15">
<Inverter name="inv16">
<Inverter name="inv17">
<Inverter name="inv18">
<Inverter name="inv19">
<Inverter name="inv20">
<Inverter name="inv21">
<Inverter name="inv22">
<Inverter name="inv23">
<Inverter name="inv24">
<Inverter name="inv25">
<Inverter name="inv26">
<Inverter name="inv27">
<Inverter name="inv28">
<Inverter name="inv29">
<Inverter name="inv30">
<Inverter name="inv31">
<Inverter name="inv32">
<Inverter name="inv33">
<Inverter name="inv34">
<Inverter name="inv35">
<Inverter name="inv36">
<Inverter name="inv37">
<Inverter name="inv38">
<Inverter name="inv39">
<Inverter name="inv40">
<Inverter name="inv41">
<Inverter name="inv42">
<Inverter name="inv43">
<Inverter name="inv44">
<Inverter name="inv45">
<Inverter name="inv46">
<Inverter name="inv47">
<Inverter name="inv48">
<Inverter name="inv49">
<Inverter name="inv50">
<Inverter name="inv51">
<Inverter name="inv52">
<Inverter name="inv53">
<Inverter name="inv54">
<Inverter name="inv55">
<Inverter name="inv56">
<Inverter name="inv57">
<Inverter name="inv58">
<Inverter name="inv59">
<Inverter name="inv60">
<Inverter name="inv61">
<Inverter name="inv62">
<Inverter name="inv63">
<Inverter name="inv64">
<Inverter name="inv65">
<Inverter name="inv66">
<Inverter name="inv67">
<Inverter name="inv68">
<Inverter name="inv69">
<Inverter name="inv70">
<Inverter name="inv71">
<Inverter name="inv72">
<Inverter name="inv73">
<Inverter name="inv74">
<Inverter name="inv75">
<Inverter name="inv76">
<Inverter name="inv77">
<Inverter name="inv78">
<Inverter name="inv79">
<Inverter name="inv80">
<Inverter name="inv81">
<Inverter name="inv82">
<Inverter name="inv83">
<Inverter name="inv84">
<Inverter name="inv85">
<Inverter name="inv86">
<Inverter name="inv87">
<Inverter name="inv88">
<Inverter name="inv89">
<Inverter name="inv90">
<Inverter name="inv91">
<Inverter name="inv92">
<Inverter name="inv93">
<Inverter name="inv94">
<Inverter name="inv95">
<Inverter name="inv96">
<Inverter name="inv97">
<Inverter name="inv98">
<Inverter name="inv99">
<Inverter name="inv100">
<Inverter name="inv101">
<Inverter name="inv102">
<Inverter name="inv103">
<Inverter name="inv104">
<Inverter name="inv105">
<Inverter name="inv106">
<Inverter name="inv107">
<Inverter name="inv108">
<Inverter name="inv109">
<Inverter name="inv110">
<Inverter name="inv111">
<Inverter name="inv112">
<Inverter name="inv113">
<Inverter name="inv114">
<Inverter name="inv115">
<Inverter name="inv116">
<Inverter name="inv117">
<Inverter name="inv118">
<Inverter name="inv119">
<Inverter name="inv120">
<Inverter name="inv121">
<Inverter name="inv122">
<Inverter name="inv123">
<Inverter name="inv124">
<Inverter name="inv125">
<Inverter name="inv126">
<Inverter name="inv127">
<Inverter name="inv128">
<Inverter name="inv129">
<Inverter name="inv130">
<Inverter name="inv131">
<Inverter name="inv132">
<Inverter name="inv133">
<Inverter name="inv134">
<Inverter name="inv135">
<Inverter name="inv136">
<Inverter name="inv137">
<Inverter name="inv138">
<Inverter name="inv139">
<Inverter name="inv140">
<Inverter name="inv141">
<Inverter name="inv142">
<Inverter name="inv143">
<Inverter name="inv144">
<Inverter name="inv145">
<Inverter name="inv146">
<Inverter name="inv147">
<Inverter name="inv148">
<Inverter name="inv149">
<Inverter name="inv150">
<Inverter name="inv151">
<Inverter name="inv152">
<Inverter name="inv153">
<Inverter name="inv154">
<Inverter name="inv155">
<Inverter name="inv156">
<Inverter name="inv157">
<Inverter name="inv158">
<Inverter name="inv159">
<Inverter name="inv160">
<Inverter name="inv161">
<Inverter name="inv162">
<Inverter name="inv163">
<Inverter name="inv164">
<Inverter name="inv165">
<Inverter name="inv166">
<Inverter name="inv167">
<Inverter name="inv168">
<Inverter name="inv169">
<Inverter name="inv170">
<Inverter name="inv171">
<Inverter name="inv172">
<Inverter name="inv173">
<Inverter name="inv174">
<Inverter name="inv175">
<Inverter name="inv176">
<Inverter name="inv177">
<Inverter name="inv178">
<Inverter name="inv179">
<Inverter name="inv180">
<Inverter name="inv181">
<Inverter name="inv182">
<Inverter name="inv183">
<Inverter name="inv184">
<Inverter name="inv185">
<Inverter name="inv186">
<Inverter name="inv187">
<Inverter name="inv188">
<Inverter name="inv189">
<Inverter name="inv190">
<Inverter name="inv191">
<Inverter name="inv192">
<Inverter name="inv193">
<Inverter name="inv194">
<Inverter name="inv195">
<Inverter name="inv196">
<Inverter name="inv197">
<Inverter name="inv198">
<Inverter name="inv199">
<Inverter name="inv200">
<Inverter name="inv201">
<Inverter name="inv202">
<Inverter name="inv203">
<Inverter name="inv204">
<Inverter name="inv205">
<Inverter name="inv206">
<Inverter name="inv207">
<Inverter name="inv208">
<Inverter name="inv209">
<Inverter name="inv210">
<Inverter name="inv211">
<Inverter name="inv212">
<Inverter name="inv213">
<Inverter name="inv214">
<Inverter name="inv215">
<Inverter name="inv216">
<Inverter name="inv217">
<Inverter name="inv218">
<Inverter name="inv219">
<Inverter name="inv220">
<Inverter name="inv221">
<Inverter name="inv222">
<Inverter name="inv223">
<Inverter name="inv224">
<Inverter name="inv225">
<Inverter name="inv226">
<Inverter name="inv227">
<Inverter name="inv228">
<Inverter name="inv229">
<Inverter name="inv230">
<Inverter name="inv231">
<Inverter name="inv232">
<Inverter name="inv233">
<Inverter name="inv234">
<Inverter name="inv235">
<Inverter name="inv236">
<Inverter name="inv237">
<Inverter name="inv238">
<Inverter name="inv239">
<Inverter name="inv240">
<Inverter name="inv241">
<Inverter name="inv242">
<Inverter name="inv243">
<Inverter name="inv244">
<Inverter name="inv245">
<Inverter name="inv246">
<Inverter name="inv247">
<Inverter name="inv248">
<Inverter name="inv249">
<Inverter name="inv250">
<Inverter name="inv251">
<Inverter name="inv252">
<Inverter name="inv253">
<Inverter name="inv254">
<Inverter name="inv255">
<ScriptedSyncAction name="leaf" id="leaf"/>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
</Inverter>
  </BehaviorTree>
</root>
