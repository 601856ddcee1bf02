/* C40SDOFZ.C: a variant of the seed's C40SDOF.C (appendix B; see C40SDOF.C for the
 * extraction note) that computes the modal parameters with the report's section 5.5
 * correction for frequency warping instead of the bilinear formulas (2.8)-(2.9):
 *   poles z = -a1/2 +- j sqrt(a2 - a1^2/4)            (eq. 5.6)
 *   s = fs ln(z): Re s = fs ln|z| = (fs/2) ln(a2), Im s = fs arg(z)   (eq. 5.7)
 *   omega = |s|, zeta = |Re s| / omega                 (eq. 5.8)
 * The modal constant is still eq. (2.10). TI's rts40 offers no log or atan here, so the
 * kernel carries its own: zln (range reduction to [0.75, 1.5) and the atanh series) and
 * zatan2 (two half-angle reductions and the arctangent series), each accurate to the C40's
 * single precision. Where the poles are not a complex pair the stored omega and zeta are 0.
 * Not printed in the report: written for c40emu (issue 18), everything else as C40SDOF.C.
 */
/*****
PROGRAM: C40SDOFZ.C (C40 Source Code; C40SDOF.C with the section 5.5 correction)

DESCRIPTION: C40 code that is downloaded onto the C40 system using the PCSDOF.C host program via the application NETAPI library. The code in the ISR reads two signals, an excitation and a response of a low frequency flexible structure and trains an adaptive IIR filter to identify the fundamental mode of vibration in real-time.

>>> SAMPLING FREQUENCY = 4 kHz <<<

Hadi Alhassani, KUAE

12/26/1996

*****/
/*****
Header Files
*****/
#include "c:\dsptools\math.h"      /* math library */
#include "c:\dsptools\intpt40.h"   /* Interrupt support (PRSL) */
#include "c:\dsptools\compt40.h"  /* Comm port support (PRSL) */
#include "carrier.h"              /* Defines pointers to DSPLINK registers for DM */
/*****
Define Constants
*****/
#define BUF_SIZE 3000      /* Define array size */
#define LIA_CHAN_NO 1     /* Comm port channel number */
/*****
Global Variables
*****/
long int counter = 0, index = 0;
long y, u;
float yk=0,yk1=0,yk2=0,uk=0,uk1=0,uk2=0;
float TempW[BUF_SIZE], TempZ[BUF_SIZE], TempM[BUF_SIZE];
float WW1[BUF_SIZE], WW2[BUF_SIZE], WW3[BUF_SIZE];
float P1=0, P2=0, P3=0, alpha=0.01, fs=333.33;
float TY, TU, FY=0, FU=0, ya1=0, ya2=0, ya3=0, ya4=0;
float yf1=0, yf2=0, yf3=0, yf4=0;
float xa=0, xa1=0, xa2=0, xa3=0, xa4=0;
float xf=0, xf1=0, xf2=0, xf3=0, xf4=0;
float W1=0, W2=0, W3=0, yout=0, val=0, temp=0;
float e=0, omega=0, zeta=0, ms=0, b=0, a1=0, a2=0;
float disc=0, zre=0, zim=0, lnr=0, th=0;
/*****/
void c_int04(void); /* Function prototype for the IIOF1 ISR */
float zln(float x);
float zatan2(float y, float x);

/*****
Main Program
*****/
void main(void)
{
volatile int dummy;

for(index=0; index<=BUF_SIZE-1; index++){
    TempW[index]=0;
    TempZ[index]=0;
    TempM[index]=0;
    WW1[index]=0;
    WW2[index]=0;
    WW3[index]=0;
}
index=0;

asm(" PUSH AR0");          /* Set Up C40 Interrupts */
asm(" PUSH DP");          /* assembly language instructions */
asm(" LDI 030H,AR0");      /* needed to perform an interrupt */
asm(" LSH 16,AR0");       /* acknowledge instruction to allow */
asm(" IACK *AR0");        /* external interrupts to the C40. */
asm(" POP DP");
asm(" POP AR0");

INT_DISABLE();           /* Global disable of interrupts */
set_ivtp(DEFAULT);      /* Set IVTP on 512 word boundary, */
                        /* see vector in linker file */

install_int_vector((void *)c_int04, 0x04); /* Set the IIOF1 int vector */
load_iif(0x00B0);       /* Enable the IIF01 pin to be level trigger interrupt */

/* Set up DSPLINK registers for the DMCB and DM. */
dummy = *DM1_RESET;     /* Do a read to Reset the Site A DM */
*DM1_ROUTE = 0x0000;    /* Set LKCLK1 to choose MCLK1 as system clock */
*DM1_INT_MASK = 0x00010000; /* Interrupt when Input Data Regs are full */
*DM1_AMELIA_CTRL = 0xB30000; /* CM6=0, board now in reset */
*DM1_AMELIA_CTRL = 0xF30000; /* CM6=1, calibration cycle started */
                        /* CM0=1 CM1=1 and CM4=1; use MCLK1 as system clock*/
*DM1_USER_CONTROL = 0xA8E00000; /* Selcet prescale factor, clock source */
                        /* PT11=PT10=1,CS11=CS10=0,MCD1=1 and MCD2=1 */
                        /* SAMPLING RATE IS NOW SET TO 4kHz */
*DM1_CONFIGURATION = 0xB3900000; /* Write the KEY for the Crystal ADM */

INT_ENABLE(); /* Globally enable interrupts */

/* create a while loop that activates an INT_DISABLE function to halt the C40
operations as soon as the arrays are full, then send the data to the Host PC */

while(index <= BUF_SIZE){
  if(index == BUF_SIZE){
    INT_DISABLE();
    send_msg(LIA_CHAN_NO,TempW,BUF_SIZE,1);
    while(chk_dma(LIA_CHAN_NO));
    send_msg(LIA_CHAN_NO,TempZ,BUF_SIZE,1);
    while(chk_dma(LIA_CHAN_NO));
    send_msg(LIA_CHAN_NO,TempM,BUF_SIZE,1);
    while(chk_dma(LIA_CHAN_NO));
    send_msg(LIA_CHAN_NO,WW1,BUF_SIZE,1);
    while(chk_dma(LIA_CHAN_NO));
    send_msg(LIA_CHAN_NO,WW2,BUF_SIZE,1);
    while(chk_dma(LIA_CHAN_NO));
    send_msg(LIA_CHAN_NO,WW3,BUF_SIZE,1);
    while(chk_dma(LIA_CHAN_NO));
  } /* end of if statement */
} /* end of while loop */
} /* end of main program */

/*****
Interrupt Service Routine
This subroutine contains the data acquisition and system identification code. It is
executed at the sampling rate.
*****/
void c_int04(void)
{
  volatile long clear;
  clear = *DM1_INT_STATUS; /*Read Interrupt Status Regis to Clear Interrupts */
  y = *DM1_CH0_IN_DATA; /* Read Channel 0 Input Data Register */
  u = *DM1_CH1_IN_DATA; /* Read Channel 1 Input Data Register */

  y = (y >> 16); /* Shift data by 16 bits to map DSPLINK */
  u = (u >> 16);
  TY = -1*((float)y)/16384; /* True value in volts */
  TU = -1*((float)u)/16384;

  /* Implement a 4th order low-pass Butterworth filter on both inputs. ( wc = 20 Hz) */
  /* Response Signal (Channel 0) */

xa4=xa3;
xa3=xa2;
xa2=xa1;
xa1=xa;
xa=TY;
ya4=ya3;
ya3=ya2;
ya2=ya1;
ya1=FY;
FY=3.917907865*ya1-5.757076379*ya2+3.760349508*ya3-
0.921181929*ya4+1.0e-08*(5.845142437*xa+23.380569747*xa1+
35.070854487*xa2+23.380569747*xa3+5.845142437*xa4);

/* Excitationi Signal (Channel 1) */
xf4=xf3;
xf3=xf2;
xf2=xf1;
xf1=xf;
xf=TU;
yf4=yf3;
yf3=yf2;
yf2=yf1;
yf1=FU;
FU=3.917907865*yf1-5.757076379*yf2+3.760349508*yf3-
0.921181929*yf4+1.0e-08*(5.845142437*xf+23.380569747*xf1+
35.070854487*xf2+23.380569747*xf3+5.845142437*xf4);

counter += 1;
if(counter == 12){          /* time decimation to set effective fs */

    /***** REAL-TIME SYSTEM IDENTIFICATION CODE *****/

    yk2=yk1;
    yk1=yk;
    yk=FY;          /* filtered system response */
    uk2=uk1;
    uk1=uk;
    uk=FU;          /*filtered system excitation */
    P1 = uk-(2*uk1)+uk2;          /* linear combiner (adaptive IIR filter) inputs */
    P2 = yk1;
    P3 = yk2;
    val = P1*P1+P2*P2+P3*P3; /* Normalizer */
    yout = P1*W1+P2*W2+P3*W3;    /* linear combiner output */
e = yk-yout;                /* Error */
W1 = W1+e*alpha*(P1/val);   /* Widrow-Hoff Delta Rule */
W2 = W2+e*alpha*(P2/val);
W3 = W3+e*alpha*(P3/val);
b = W1;                    /* evaluate the filter coefficients using the weights of the LC */
a1 = -W2;
a2 = -W3;
disc = a2 - a1*a1/4;       /* section 5.5: poles of z^2 + a1 z + a2 (eq. 5.6) */
if(disc > 0){
    zre = -a1/2;
    zim = sqrt(disc);
    lnr = 0.5*zln(a2);      /* ln|z|, since |z|^2 = a2 */
    th = zatan2(zim, zre);  /* arg z */
    omega = fs*sqrt(lnr*lnr + th*th);   /* |s|, s = fs ln z (eq. 5.7, 5.8) */
    if(lnr < 0) zeta = -fs*lnr/omega; else zeta = fs*lnr/omega;
} else {
    omega = 0;
    zeta = 0;
}
ms = 4*b/(1-a1+a2);
TempW[index]=omega;       /* store modal parameter results in arrays */
TempZ[index]=zeta;
TempM[index]=ms;
WW1[index]=W1;           /* store weights in arrays */
WW2[index]=W2;
WW3[index]=W3;
index += 1;
counter = 0;
} /* end if statement that sets effective fs */
} /* end Interrupt Service Routine */

/*****
ln(x) for x > 0: x = m 2^k with 0.75 <= m < 1.5, ln x = k ln 2 + 2 atanh(t),
t = (m-1)/(m+1), |t| <= 0.2; the series to t^9 leaves an error below 1e-8.
*****/
float zln(float x)
{
    float k, t, t2;
    k = 0;
    if(x <= 0) return 0;
    while(x >= 1.5){ x = x*0.5; k = k+1; }
    while(x < 0.75){ x = x*2; k = k-1; }
    t = (x-1)/(x+1);
    t2 = t*t;
    return k*0.69314718 + t*(2 + t2*(0.66666667 + t2*(0.4 + t2*(0.28571429 + t2*0.22222222))));
}

/*****
atan2(y, x) for y > 0 (the upper pole of a complex pair): the angle of the smaller over the
larger of |x| and y, in [0, 1], is halved twice (atan t = 2 atan(t/(1+sqrt(1+t^2)))) to at
most 0.2, then the arctangent series to t^9.
*****/
float zatan2(float y, float x)
{
    float ax, t, t2, a;
    long swap;
    ax = x;
    if(ax < 0) ax = -ax;
    if(ax >= y){ t = y/ax; swap = 0; } else { t = ax/y; swap = 1; }
    t = t/(1+sqrt(1+t*t));
    t = t/(1+sqrt(1+t*t));
    t2 = t*t;
    a = 4*t*(1 - t2*(0.33333333 - t2*(0.2 - t2*(0.14285714 - t2*0.11111111))));
    if(swap) a = 1.5707963 - a;
    if(x < 0) a = 3.1415927 - a;
    return a;
}
